// Mesh files through assimp with an IOSystem of ours (see mesh_file.hpp).
#include "collision/mesh_file.hpp"

#include <assimp/IOStream.hpp>
#include <assimp/IOSystem.hpp>
#include <assimp/Importer.hpp>
#include <assimp/postprocess.h>
#include <assimp/scene.h>
#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <map>
#include <sstream>
#include <utility>

namespace cukekin::col {

namespace {

std::string quoted(const std::string& text) { return "'" + text + "'"; }

// A regular file's bytes, read once when it was opened: what assimp parses is what was
// counted, whatever is written to the file meanwhile.
class FileStream final : public Assimp::IOStream {
 public:
  explicit FileStream(std::vector<char> bytes) : bytes_(std::move(bytes)) {}

  std::size_t Read(void* buffer, std::size_t size, std::size_t count) override {
    if (size == 0 || count == 0) return 0;
    const std::size_t left = bytes_.size() - std::min(position_, bytes_.size());
    const std::size_t whole = std::min(count, left / size);  // items that fit before the end
    std::memcpy(buffer, bytes_.data() + position_, whole * size);
    position_ += whole * size;
    return whole;
  }
  std::size_t Write(const void*, std::size_t, std::size_t) override { return 0; }
  aiReturn Seek(std::size_t offset, aiOrigin origin) override {
    const std::size_t size = bytes_.size();
    std::size_t base = origin == aiOrigin_SET ? 0 : origin == aiOrigin_CUR ? position_ : size;
    if (offset > size || base + offset > size) return aiReturn_FAILURE;
    position_ = base + offset;
    return aiReturn_SUCCESS;
  }
  std::size_t Tell() const override { return position_; }
  std::size_t FileSize() const override { return bytes_.size(); }
  void Flush() override {}

 private:
  std::vector<char> bytes_;
  std::size_t position_ = 0;
};

// The bytes of an open file, at most `size` (fewer when it shrank).
std::vector<char> read_all(int fd, std::size_t size) {
  std::vector<char> bytes(size);
  std::size_t done = 0;
  while (done < size) {
    const ssize_t got = ::pread(fd, bytes.data() + done, size - done, static_cast<off_t>(done));
    if (got < 0 && errno == EINTR) continue;
    if (got <= 0) break;
    done += static_cast<std::size_t>(got);
  }
  bytes.resize(done);
  return bytes;
}

// The OBJ and MTL statements that each make a material, a mesh or a group in assimp (~25 KB
// for a material, and a linear search through them all): lines starting with one.
std::uint64_t named_statements(const std::vector<char>& bytes) {
  static const char* const kNamed[] = {"usemtl", "newmtl", "mtllib", "o", "g"};
  std::uint64_t count = 0;
  std::size_t i = 0;
  const std::size_t n = bytes.size();
  while (i < n) {
    while (i < n && (bytes[i] == ' ' || bytes[i] == '\t')) ++i;
    std::size_t end = i;
    while (end < n && bytes[end] != ' ' && bytes[end] != '\t' && bytes[end] != '\n' &&
           bytes[end] != '\r')
      ++end;
    const std::string word(bytes.data() + i, end - i);
    for (const char* named : kNamed)
      if (word == named) ++count;
    const void* newline = std::memchr(bytes.data() + end, '\n', n - end);
    if (newline == nullptr) break;
    i = static_cast<std::size_t>(static_cast<const char*>(newline) - bytes.data()) + 1;
  }
  return count;
}

// Opens regular files only, each and all together within the byte budget; the first refusal
// that is not a missing file is kept (assimp would go on without a material file).
class CheckedIO final : public Assimp::IOSystem {
 public:
  CheckedIO(std::uint64_t budget, std::uint64_t max_named) : budget_(budget), max_named_(max_named) {}

  bool Exists(const char* file) const override {
    struct stat status;
    return file != nullptr && ::stat(file, &status) == 0;  // a FIFO exists: Open refuses it
  }
  char getOsSeparator() const override { return '/'; }

  Assimp::IOStream* Open(const char* file, const char* mode) override {
    if (file == nullptr) return nullptr;
    const std::string name(file);
    if (mode == nullptr || std::strchr(mode, 'w') != nullptr || std::strchr(mode, 'a') != nullptr ||
        std::strchr(mode, '+') != nullptr) {
      refuse(name + " was to be opened for writing");
      return nullptr;
    }
    // O_NONBLOCK: opening a FIFO does not wait for a writer; fstat then refuses it.
    const int fd = ::open(file, O_RDONLY | O_NONBLOCK | O_CLOEXEC | O_NOCTTY);
    if (fd < 0) {
      const int error = errno;
      if (error != ENOENT) refuse(quoted(name) + " cannot be read: " + std::strerror(error));
      else missing_.push_back(name);
      return nullptr;
    }
    struct stat status;
    if (::fstat(fd, &status) != 0 || !S_ISREG(status.st_mode)) {
      ::close(fd);
      refuse(quoted(name) + " is not a regular file");
      return nullptr;
    }
    const auto size = static_cast<std::uint64_t>(status.st_size);
    if (size > budget_) {
      ::close(fd);
      refuse_size(name, size, 0);
      return nullptr;
    }
    std::vector<char> bytes = read_all(fd, static_cast<std::size_t>(size));
    ::close(fd);
    // A file opened again counts once, at the most it held (it may have grown meanwhile).
    const auto id = std::make_pair(static_cast<std::uint64_t>(status.st_dev),
                                   static_cast<std::uint64_t>(status.st_ino));
    auto& before = seen_[id];
    const std::uint64_t named = max_named_ > 0 ? named_statements(bytes) : 0;
    const std::uint64_t more_bytes = bytes.size() > before.first ? bytes.size() - before.first : 0;
    const std::uint64_t more_named = named > before.second ? named - before.second : 0;
    if (used_ + more_bytes > budget_) {
      refuse_size(name, bytes.size(), used_ - std::min<std::uint64_t>(used_, before.first));
      return nullptr;
    }
    if (max_named_ > 0 && named_ + more_named > max_named_) {
      refuse(quoted(name) + " brings the usemtl, newmtl, mtllib, o and g lines read to " +
             std::to_string(named_ + more_named) + ", more than the " + std::to_string(max_named_) +
             " a mesh may have: join its groups and materials");
      return nullptr;
    }
    used_ += more_bytes;
    named_ += more_named;
    before = {std::max<std::uint64_t>(before.first, bytes.size()), std::max(before.second, named)};
    files_.push_back(name);
    return new FileStream(std::move(bytes));
  }
  void Close(Assimp::IOStream* stream) override { delete stream; }

  const std::string& refused() const { return refused_; }
  const std::vector<std::string>& files() const { return files_; }

 private:
  void refuse(const std::string& why) {
    if (refused_.empty()) refused_ = why;
  }
  void refuse_size(const std::string& name, std::uint64_t size, std::uint64_t others) {
    std::ostringstream text;
    text << quoted(name) << " is " << size << " bytes";
    if (others > 0) text << ", with the " << others << " of the files read before it";
    text << " more than the " << budget_ << " (MAX_MESH_BYTES) a mesh may read";
    refuse(text.str());
  }
  std::uint64_t budget_;
  std::uint64_t max_named_;  // 0: not counted (not an OBJ)
  std::uint64_t used_ = 0;
  std::uint64_t named_ = 0;
  std::map<std::pair<std::uint64_t, std::uint64_t>, std::pair<std::uint64_t, std::uint64_t>> seen_;
  std::string refused_;
  std::vector<std::string> files_;
  std::vector<std::string> missing_;
};

std::string lower_extension(const std::string& path) {
  const auto slash = path.find_last_of('/');
  const auto dot = path.find_last_of('.');
  if (dot == std::string::npos || (slash != std::string::npos && dot < slash)) return "";
  std::string ext = path.substr(dot + 1);
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return ext;
}

bool is_format(const std::string& ext) {
  std::istringstream formats(kMeshFormats);
  std::string one;
  while (formats >> one)
    if (one == ext) return true;
  return false;
}

}  // namespace

MeshData load_mesh_file(const std::string& path, const double scale[3], std::uint64_t max_bytes,
                        std::uint64_t max_triangles) {
  const std::string ext = lower_extension(path);
  if (!is_format(ext))
    throw MeshFileError("is not one of the formats read (" + std::string(kMeshFormats) +
                        " by extension): convert it to STL or OBJ");
  Assimp::Importer importer;
  // the importer owns and deletes it
  auto* io = new CheckedIO(max_bytes, ext == "obj" ? kMaxObjNamed : 0);
  importer.SetIOHandler(io);
  // What coal's loader sets: only positions and triangles are kept.
  importer.SetPropertyInteger(AI_CONFIG_PP_RVC_FLAGS,
                              aiComponent_TANGENTS_AND_BITANGENTS | aiComponent_COLORS |
                                  aiComponent_BONEWEIGHTS | aiComponent_ANIMATIONS |
                                  aiComponent_LIGHTS | aiComponent_CAMERAS | aiComponent_TEXTURES |
                                  aiComponent_TEXCOORDS | aiComponent_MATERIALS |
                                  aiComponent_NORMALS);
  importer.SetPropertyInteger(AI_CONFIG_PP_SBP_REMOVE, aiPrimitiveType_LINE | aiPrimitiveType_POINT);
  const aiScene* scene = importer.ReadFile(
      path.c_str(), aiProcess_SortByPType | aiProcess_Triangulate | aiProcess_RemoveComponent |
                        aiProcess_ImproveCacheLocality | aiProcess_FindDegenerates |
                        aiProcess_JoinIdenticalVertices);
  if (!io->refused().empty())
    throw MeshFileError("reads a file that is refused: " + io->refused());
  if (scene == nullptr)
    throw MeshFileError(std::string("could not be read by assimp: ") +
                        importer.GetErrorString());
  const auto index = importer.GetPropertyInteger("importerIndex", -1);
  if (index < 0 || static_cast<std::size_t>(index) != importer.GetImporterIndex(ext.c_str()))
    throw MeshFileError("was not read as " + ext);
  if (!scene->HasMeshes() || scene->mRootNode == nullptr)
    throw MeshFileError("has no meshes");
  // Count first: instances of one mesh in many nodes multiply its triangles.
  std::uint64_t triangles = 0, vertices = 0, depth_work = 0;
  std::vector<const aiNode*> stack{scene->mRootNode};
  while (!stack.empty()) {
    const aiNode* node = stack.back();
    stack.pop_back();
    for (const aiNode* up = node->mParent; up != nullptr; up = up->mParent) ++depth_work;
    for (unsigned i = 0; i < node->mNumMeshes; ++i) {
      if (node->mMeshes[i] >= scene->mNumMeshes)
        throw MeshFileError("names a mesh it does not hold");
      const aiMesh* mesh = scene->mMeshes[node->mMeshes[i]];
      triangles += mesh->mNumFaces;
      vertices += mesh->mNumVertices;
    }
    if (depth_work > 64 * max_triangles)  // placing the vertices walks up every node's parents
      throw MeshFileError("has its nodes nested too deeply");
    for (unsigned i = node->mNumChildren; i-- > 0;) stack.push_back(node->mChildren[i]);
  }
  if (triangles > max_triangles)
    throw MeshFileError("has " + std::to_string(triangles) +
                        " triangles, more than the " + std::to_string(max_triangles) +
                        " (MAX_MESH_TRIANGLES) a mesh may have: simplify it");
  if (triangles == 0 || vertices < 3)
    throw MeshFileError("has no triangles");
  MeshData data;
  data.vertices.reserve(3 * vertices);
  data.triangles.reserve(3 * triangles);
  // Depth first, a node's meshes before its children's (the order coal's loader adds them).
  stack.assign(1, scene->mRootNode);
  std::uint64_t offset = 0;
  while (!stack.empty()) {
    const aiNode* node = stack.back();
    stack.pop_back();
    aiMatrix4x4 transform = node->mTransformation;
    for (const aiNode* up = node->mParent; up != nullptr; up = up->mParent)
      if (up->mParent != nullptr) transform = up->mTransformation * transform;  // not the root's
    for (unsigned i = 0; i < node->mNumMeshes; ++i) {
      const aiMesh* mesh = scene->mMeshes[node->mMeshes[i]];
      for (unsigned j = 0; j < mesh->mNumVertices; ++j) {
        aiVector3D p = mesh->mVertices[j];
        p *= transform;
        data.vertices.push_back(p.x * scale[0]);
        data.vertices.push_back(p.y * scale[1]);
        data.vertices.push_back(p.z * scale[2]);
      }
      for (unsigned j = 0; j < mesh->mNumFaces; ++j) {
        const aiFace& face = mesh->mFaces[j];
        if (face.mNumIndices != 3)
          throw MeshFileError("has a face that is not a triangle");
        for (unsigned k = 0; k < 3; ++k) {
          if (face.mIndices[k] >= mesh->mNumVertices)
            throw MeshFileError("has triangles of missing vertices");
          data.triangles.push_back(static_cast<std::int32_t>(offset + face.mIndices[k]));
        }
      }
      offset += mesh->mNumVertices;
    }
    for (unsigned i = node->mNumChildren; i-- > 0;) stack.push_back(node->mChildren[i]);
  }
  data.files = io->files();
  return data;
}

}  // namespace cukekin::col
