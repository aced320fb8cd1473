#include "firmware_if/shm_segment.hpp"

#include <cerrno>
#include <cstring>
#include <fcntl.h>
#include <new>
#include <stdexcept>
#include <unistd.h>
#include <utility>

#include <sys/mman.h>
#include <sys/stat.h>

namespace icub::firmware_if {
namespace {

std::runtime_error failed(const std::string& name, const char* call, int error) {
  return std::runtime_error(name + ": " + call + " failed: " + std::strerror(error));
}

// A write lock on one byte of the file, for this open file description; false when another
// description holds it.
bool lock_byte(int fd, off_t byte, const std::string& name) {
  struct flock fl {};
  fl.l_type = F_WRLCK;
  fl.l_whence = SEEK_SET;
  fl.l_start = byte;
  fl.l_len = 1;
  if (::fcntl(fd, F_OFD_SETLK, &fl) == 0) return true;
  if (errno == EAGAIN || errno == EACCES) return false;
  throw failed(name, "fcntl(F_OFD_SETLK)", errno);
}

// Whether another open file description holds a lock on the byte.
bool byte_locked(int fd, off_t byte) noexcept {
  struct flock fl {};
  fl.l_type = F_WRLCK;
  fl.l_whence = SEEK_SET;
  fl.l_start = byte;
  fl.l_len = 1;
  if (::fcntl(fd, F_OFD_GETLK, &fl) != 0) return true;  // unknown: not to be taken for dead
  return fl.l_type != F_UNLCK;
}

// The owner's pid as its header says (0 when the file is too short to have one).
int header_owner_pid(int fd) noexcept {
  std::int32_t pid = 0;
  const auto at = static_cast<off_t>(offsetof(ShmHeader, owner_pid));
  return ::pread(fd, &pid, sizeof pid, at) == static_cast<ssize_t>(sizeof pid) ? pid : 0;
}

void check_name(const std::string& name) {
  if (name.size() < 2 || name[0] != '/' || name.find('/', 1) != std::string::npos ||
      name.size() > 240) {
    throw std::runtime_error(name +
                             ": a shared memory segment is named like \"/icub-left_hip\" (one "
                             "leading slash, at most 240 characters)");
  }
}

}  // namespace

ShmSegment::~ShmSegment() { close(); }

ShmSegment::ShmSegment(ShmSegment&& o) noexcept
    : name_(std::move(o.name_)),
      fd_(std::exchange(o.fd_, -1)),
      header_(std::exchange(o.header_, nullptr)),
      data_(std::exchange(o.data_, nullptr)),
      map_bytes_(std::exchange(o.map_bytes_, 0)),
      owner_(std::exchange(o.owner_, false)),
      reclaimed_from_(o.reclaimed_from_) {}

ShmSegment& ShmSegment::operator=(ShmSegment&& o) noexcept {
  if (this != &o) {
    close();
    name_ = std::move(o.name_);
    fd_ = std::exchange(o.fd_, -1);
    header_ = std::exchange(o.header_, nullptr);
    data_ = std::exchange(o.data_, nullptr);
    map_bytes_ = std::exchange(o.map_bytes_, 0);
    owner_ = std::exchange(o.owner_, false);
    reclaimed_from_ = o.reclaimed_from_;
  }
  return *this;
}

void ShmSegment::close() noexcept {
  if (header_ != nullptr) ::munmap(header_, map_bytes_);
  // The name goes before the lock: nobody can take the segment for a dead owner's meanwhile.
  if (owner_ && !name_.empty()) ::shm_unlink(name_.c_str());
  if (fd_ >= 0) ::close(fd_);
  header_ = nullptr;
  data_ = nullptr;
  fd_ = -1;
  owner_ = false;
}

ShmSegment ShmSegment::create(const std::string& name, std::size_t bytes) {
  check_name(name);
  ShmSegment s;
  s.name_ = name;
  s.map_bytes_ = sizeof(ShmHeader) + bytes;
  // A few attempts: a dead owner's segment is removed, then the name is free (unless another
  // process starting the same session takes it first).
  for (int attempt = 0; attempt < 4; ++attempt) {
    const int fd = ::shm_open(name.c_str(), O_CREAT | O_EXCL | O_RDWR, 0600);
    if (fd < 0) {
      if (errno != EEXIST) throw failed(name, "shm_open", errno);
      int pid = 0;
      const ShmRemoval r = remove_if_dead(name, &pid);
      if (r == ShmRemoval::kInUse) {
        throw std::runtime_error(name + ": in use by its owner, pid " + std::to_string(pid) +
                                 ", which is alive (another run of the same session?)");
      }
      if (r == ShmRemoval::kRemoved) s.reclaimed_from_ = pid;
      continue;
    }
    s.fd_ = fd;
    if (!lock_byte(fd, 0, name)) {  // the name is no longer ours to remove
      throw std::runtime_error(name + ": another process took the segment as it was created");
    }
    s.owner_ = true;  // the name removed by s's destructor from here on
    if (::ftruncate(fd, static_cast<off_t>(s.map_bytes_)) != 0) {
      throw failed(name, "ftruncate", errno);
    }
    void* p = ::mmap(nullptr, s.map_bytes_, PROT_READ | PROT_WRITE, MAP_SHARED, fd, 0);
    if (p == MAP_FAILED) throw failed(name, "mmap", errno);
    s.header_ = new (p) ShmHeader;
    s.data_ = static_cast<char*>(p) + sizeof(ShmHeader);
    s.header_->owner_pid.store(static_cast<std::int32_t>(::getpid()), std::memory_order_relaxed);
    return s;
  }
  throw std::runtime_error(name + ": could not be created (other processes keep creating it)");
}

ShmAttach ShmSegment::attach(const std::string& name, std::size_t bytes, std::uint64_t magic,
                             ShmSegment& out, std::string& detail) {
  check_name(name);
  out.close();
  const int fd = ::shm_open(name.c_str(), O_RDWR, 0);
  if (fd < 0) {
    if (errno != ENOENT) throw failed(name, "shm_open", errno);
    detail = "no such segment";
    return ShmAttach::kAbsent;
  }
  ShmSegment s;
  s.name_ = name;
  s.fd_ = fd;
  if (!byte_locked(fd, 0)) {
    detail = "its owner, pid " + std::to_string(header_owner_pid(fd)) +
             ", has ended (a segment left behind by an ended run)";
    return ShmAttach::kOwnerDead;
  }
  const std::size_t expected = sizeof(ShmHeader) + bytes;
  struct stat st {};
  if (::fstat(fd, &st) != 0) throw failed(name, "fstat", errno);
  if (static_cast<std::size_t>(st.st_size) != expected) {
    detail = "size " + std::to_string(st.st_size) + ", expected " + std::to_string(expected);
    return ShmAttach::kWrongSize;
  }
  void* p = ::mmap(nullptr, expected, PROT_READ | PROT_WRITE, MAP_SHARED, fd, 0);
  if (p == MAP_FAILED) throw failed(name, "mmap", errno);
  s.header_ = static_cast<ShmHeader*>(p);
  s.data_ = static_cast<char*>(p) + sizeof(ShmHeader);
  s.map_bytes_ = expected;
  if (s.header_->magic.load(std::memory_order_acquire) != magic) {
    detail = "not published by its owner (yet), or not this kind of segment";
    return ShmAttach::kNotReady;
  }
  out = std::move(s);
  return ShmAttach::kOk;
}

void ShmSegment::publish(std::uint64_t magic) noexcept {
  header_->magic.store(magic, std::memory_order_release);
}

bool ShmSegment::claim_slot(int slot, const std::string& what) {
  if (slot < 0 || slot >= kShmMaxSlots) {
    throw std::runtime_error(name_ + ": slot " + std::to_string(slot) + " of " + what +
                             ": expected 0 to " + std::to_string(kShmMaxSlots - 1));
  }
  if (!lock_byte(fd_, 1 + slot, name_)) {
    throw std::runtime_error(
        name_ + ": " + what + " (slot " + std::to_string(slot) + ") is in use by pid " +
        std::to_string(header_->slot_pid[slot].load(std::memory_order_relaxed)) +
        ", which is alive; a second one is refused");
  }
  const std::int32_t before = header_->slot_pid[slot].exchange(
      static_cast<std::int32_t>(::getpid()), std::memory_order_acq_rel);
  return before != 0;
}

bool ShmSegment::owner_alive() const noexcept { return owner_ || byte_locked(fd_, 0); }

ShmRemoval remove_if_dead(const std::string& name, int* owner_pid) noexcept {
  const int fd = ::shm_open(name.c_str(), O_RDWR, 0);
  if (fd < 0) return errno == ENOENT ? ShmRemoval::kAbsent : ShmRemoval::kInUse;
  if (owner_pid != nullptr) *owner_pid = header_owner_pid(fd);
  bool mine = false;
  try {
    mine = lock_byte(fd, 0, name);
  } catch (const std::exception&) {
    mine = false;
  }
  if (!mine) {
    ::close(fd);
    return ShmRemoval::kInUse;
  }
  // Unpublished first, under the lock: an attacher that opened it already sees it not ready.
  struct stat st {};
  if (::fstat(fd, &st) == 0 && static_cast<std::size_t>(st.st_size) >= sizeof(ShmHeader)) {
    void* p = ::mmap(nullptr, sizeof(ShmHeader), PROT_READ | PROT_WRITE, MAP_SHARED, fd, 0);
    if (p != MAP_FAILED) {
      static_cast<ShmHeader*>(p)->magic.store(0, std::memory_order_release);
      ::munmap(p, sizeof(ShmHeader));
    }
  }
  ::shm_unlink(name.c_str());
  ::close(fd);
  return ShmRemoval::kRemoved;
}

}  // namespace icub::firmware_if
