// The output pool (common/output_pool.hpp says what and why).
//
// One mutex guards a fixed array of kept blocks (no allocation while it is held), and no
// system call runs under it: mapping, madvise and unmapping happen outside, on blocks that
// no other thread can see. Fork: the child inherits the kept blocks as
// copy-on-write copies, so handing them out there would be safe, but each first write would
// copy a page the parent still maps; the child unmaps its copies instead and starts empty.
// pthread_atfork holds the mutex across fork(), so that the child never inherits it locked
// by a thread that does not exist there (the bindings only take it with the GIL held, which
// CPython's os.fork holds too, but this file does not rely on that).
#include "common/output_pool.hpp"
#include "common/simd.hpp"

#include <pthread.h>
#include <sys/mman.h>
#include <unistd.h>

#include <cstdint>
#include <cstdlib>
#include <limits>

namespace cukekin {
namespace {

struct Pool {
  pthread_mutex_t lock = PTHREAD_MUTEX_INITIALIZER;
  OutputBlock kept[kOutputPoolEntries];  // the oldest first
  std::size_t count = 0;
  std::size_t bytes = 0;

  void remove(std::size_t i) {
    bytes -= kept[i].bytes;
    for (std::size_t j = i + 1; j < count; ++j) kept[j - 1] = kept[j];
    --count;
  }
};

void fork_prepare();
void fork_parent();
void fork_child();

Pool& pool() {
  // Never destroyed: a numpy array may give its block back during the interpreter's exit,
  // after static destructors ran.
  static Pool* const p = [] {
    auto* made = new Pool;
    pthread_atfork(fork_prepare, fork_parent, fork_child);
    return made;
  }();
  return *p;
}

void fork_prepare() { pthread_mutex_lock(&pool().lock); }
void fork_parent() { pthread_mutex_unlock(&pool().lock); }
void fork_child() {
  Pool& p = pool();
  for (std::size_t i = 0; i < p.count; ++i) munmap(p.kept[i].data, p.kept[i].bytes);
  p.count = 0;
  p.bytes = 0;
  pthread_mutex_init(&p.lock, nullptr);  // held by the parent's forking thread: made anew
}

class Locked {
 public:
  explicit Locked(Pool& p) : p_(p) { pthread_mutex_lock(&p_.lock); }
  ~Locked() { pthread_mutex_unlock(&p_.lock); }
  Locked(const Locked&) = delete;
  Locked& operator=(const Locked&) = delete;

 private:
  Pool& p_;
};

// Blocks taken out of the pool under the lock, unmapped after it (an unmapping of 100 MB
// frees its pages: milliseconds that other threads need not wait for).
struct Victims {
  OutputBlock blocks[kOutputPoolEntries];
  std::size_t count = 0;
  void add(const OutputBlock& b) { blocks[count++] = b; }
  ~Victims() {
    for (std::size_t i = 0; i < count; ++i) munmap(blocks[i].data, blocks[i].bytes);
  }
};

// Unmaps the oldest kept blocks until `extra` more bytes fit under `cap` (and, with `slot`,
// one more entry fits).
void evict(Pool& p, std::size_t cap, std::size_t extra, bool slot, Victims& victims) {
  while (p.count > 0 && (p.bytes + extra > cap || (slot && p.count >= kOutputPoolEntries))) {
    victims.add(p.kept[0]);
    p.remove(0);
  }
}

// `bytes` fresh, 2 MB aligned: a mapping kOutputAlign longer, its head and tail cut off.
void* map_aligned(std::size_t bytes) {
  const std::size_t span = bytes + kOutputAlign;
  void* raw = mmap(nullptr, span, PROT_READ | PROT_WRITE, MAP_PRIVATE | MAP_ANONYMOUS, -1, 0);
  if (raw == MAP_FAILED) return nullptr;
  const std::uintptr_t at = reinterpret_cast<std::uintptr_t>(raw);
  const std::uintptr_t start = (at + kOutputAlign - 1) & ~(std::uintptr_t{kOutputAlign} - 1);
  const std::size_t head = start - at;
  const std::size_t tail = span - head - bytes;
  if (head > 0) munmap(raw, head);
  if (tail > 0) munmap(reinterpret_cast<void*>(start + bytes), tail);
  void* data = reinterpret_cast<void*>(start);
#if defined(MADV_HUGEPAGE)
  madvise(data, bytes, MADV_HUGEPAGE);  // as numpy asks for its large arrays; a hint only
#endif
  return data;
}

std::size_t default_cap() {
  const long pages = sysconf(_SC_PHYS_PAGES);
  const long page = sysconf(_SC_PAGESIZE);
  if (pages <= 0 || page <= 0) return kOutputPoolDefaultBytes;
  const std::size_t eighth = static_cast<std::size_t>(pages) / 8 * static_cast<std::size_t>(page);
  return eighth < kOutputPoolDefaultBytes ? eighth : kOutputPoolDefaultBytes;
}

// map_aligned once more after every kept block is unmapped: where the address space
// (RLIMIT_AS) or the commit charge (vm.overcommit_memory = 2, which counts MADV_FREE pages
// until the kernel takes them) is what is short, the pool's own kept blocks are what stood
// in the way (under RLIMIT_AS a kept 184 MiB block refused a 67 MB Jacobian that fitted
// without it: tests/test_output_pool.py). Null when the pool held none or the system has
// no memory even so.
void* map_after_emptying(std::size_t bytes) {
  Pool& p = pool();
  {
    Victims victims;
    {
      Locked hold(p);
      if (p.count == 0) return nullptr;
      while (p.count > 0) {
        victims.add(p.kept[0]);
        p.remove(0);
      }
    }
  }  // unmapped here, before the second try
  return map_aligned(bytes);
}

}  // namespace

std::size_t output_pool_cap() {
  static const std::size_t fallback = default_cap();
  const char* env = std::getenv("CUKEKIN_OUTPUT_CACHE_MB");
  if (env == nullptr) return fallback;
  // The ASCII blanks around the number are ignored, as around CUKEKIN_SIMD's value
  // (common/simd.hpp): strtoll skips the leading ones, the loop below the trailing ones
  // (without it "0 " meant the default, 1 GiB kept, where " 0" switched the pool off).
  char* end = nullptr;
  const long long mb = std::strtoll(env, &end, 10);
  if (end == env) return fallback;  // no digits (empty or blank too): the default
  while (simd::is_blank(*end)) ++end;
  if (*end != '\0' || mb < 0) return fallback;  // not a non-negative integer: the default
  constexpr long long most = static_cast<long long>(std::numeric_limits<std::size_t>::max() >> 21);
  return static_cast<std::size_t>(mb > most ? most : mb) << 20;
}

OutputBlock take_output(std::size_t bytes) {
  if (bytes > std::numeric_limits<std::size_t>::max() / 4) return {};
  const std::size_t want = bytes == 0 ? kOutputAlign : (bytes + kOutputAlign - 1) & ~(kOutputAlign - 1);
  const std::size_t cap = output_pool_cap();
  OutputBlock got;
  {
    Pool& p = pool();
    Victims victims;  // unmapped after the lock is released (declared before it)
    {
      Locked hold(p);
      evict(p, cap, 0, false, victims);  // the cap may have been lowered (0: none is handed out)
      std::size_t best = p.count;
      for (std::size_t i = p.count; i-- > 0;) {  // the newest first: it wins a tie
        const std::size_t have = p.kept[i].bytes;
        if (have >= want && have / 2 <= want && (best == p.count || have < p.kept[best].bytes)) {
          best = i;
        }
      }
      if (best < p.count) {
        got = p.kept[best];
        p.remove(best);
      }
    }
  }
  if (got.data != nullptr) return got;
  void* data = map_aligned(want);
  if (data == nullptr) data = map_after_emptying(want);
  if (data == nullptr) return {};
  return {data, want};
}

void give_back_output(OutputBlock block) noexcept {
  if (block.data == nullptr) return;
  const std::size_t cap = output_pool_cap();
  if (block.bytes > cap) {  // also the pool switched off (cap 0)
    munmap(block.data, block.bytes);
    return;
  }
#if defined(MADV_FREE)
  madvise(block.data, block.bytes, MADV_FREE);  // where unsupported, the pages stay as they are
#endif
  Pool& p = pool();
  Victims victims;
  Locked hold(p);
  evict(p, cap, block.bytes, true, victims);
  p.kept[p.count++] = block;
  p.bytes += block.bytes;
}

OutputPoolState output_pool_state() {
  const std::size_t cap = output_pool_cap();
  Pool& p = pool();
  Locked hold(p);
  return {p.count, p.bytes, cap};
}

}  // namespace cukekin
