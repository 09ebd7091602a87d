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
#include <set>
#include <sstream>
#include <utility>

namespace cukekin::col {

namespace {

std::string quoted(const std::string& text) { return "'" + text + "'"; }

// A regular file opened read-only, read within the size it had when opened.
class FileStream final : public Assimp::IOStream {
 public:
  FileStream(int fd, std::size_t size) : fd_(fd), size_(size) {}
  ~FileStream() override { ::close(fd_); }

  std::size_t Read(void* buffer, std::size_t size, std::size_t count) override {
    if (size == 0 || count == 0) return 0;
    const std::size_t left = size_ - std::min(position_, size_);
    const std::size_t whole = std::min(count, left / size);  // items that fit before the end
    std::size_t want = whole * size, done = 0;
    auto* out = static_cast<char*>(buffer);
    while (done < want) {
      const ssize_t got = ::pread(fd_, out + done, want - done, static_cast<off_t>(position_ + done));
      if (got < 0 && errno == EINTR) continue;
      if (got <= 0) break;  // the file shrank: what was read
      done += static_cast<std::size_t>(got);
    }
    position_ += done;
    return done / size;
  }
  std::size_t Write(const void*, std::size_t, std::size_t) override { return 0; }
  aiReturn Seek(std::size_t offset, aiOrigin origin) override {
    std::size_t base = origin == aiOrigin_SET ? 0 : origin == aiOrigin_CUR ? position_ : size_;
    if (offset > size_ || base + offset > size_) return aiReturn_FAILURE;
    position_ = base + offset;
    return aiReturn_SUCCESS;
  }
  std::size_t Tell() const override { return position_; }
  std::size_t FileSize() const override { return size_; }
  void Flush() override {}

 private:
  int fd_;
  std::size_t size_;
  std::size_t position_ = 0;
};

// Opens regular files only, each and all together within the byte budget; the first refusal
// that is not a missing file is kept (assimp would go on without a material file).
class CheckedIO final : public Assimp::IOSystem {
 public:
  explicit CheckedIO(std::uint64_t budget) : budget_(budget) {}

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
    const auto id = std::make_pair(static_cast<std::uint64_t>(status.st_dev),
                                   static_cast<std::uint64_t>(status.st_ino));
    if (seen_.count(id) == 0) {
      if (size > budget_ || used_ + size > budget_) {
        ::close(fd);
        std::ostringstream text;
        text << quoted(name) << " is " << size << " bytes";
        if (used_ > 0) text << ", with the " << used_ << " of the files read before it";
        text << " more than the " << budget_ << " (MAX_MESH_BYTES) a mesh may read";
        refuse(text.str());
        return nullptr;
      }
      seen_.insert(id);
      used_ += size;
    }
    files_.push_back(name);
    return new FileStream(fd, static_cast<std::size_t>(size));
  }
  void Close(Assimp::IOStream* stream) override { delete stream; }

  const std::string& refused() const { return refused_; }
  const std::vector<std::string>& files() const { return files_; }

 private:
  void refuse(const std::string& why) {
    if (refused_.empty()) refused_ = why;
  }
  std::uint64_t budget_;
  std::uint64_t used_ = 0;
  std::set<std::pair<std::uint64_t, std::uint64_t>> seen_;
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
  auto* io = new CheckedIO(max_bytes);  // the importer owns and deletes it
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
