#include "services/plant/safety_record.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <fstream>
#include <sstream>

namespace pam::services {

namespace {
std::string folder_of(const std::string& path) {
  const auto slash = path.rfind('/');
  return slash == std::string::npos ? "." : slash == 0 ? "/" : path.substr(0, slash);
}
}  // namespace

SafetyFile::SafetyFile(std::string path) : path_(std::move(path)) {}

SafetyState SafetyFile::load() const {
  SafetyState s;
  std::ifstream in(path_);
  if (!in) {
    if (errno == ENOENT) return s;
    s.kind = SafetyState::Kind::Fault;
    s.text = "the safety record " + path_ + " cannot be read (" + std::strerror(errno) + ")";
    return s;
  }
  std::string kind;
  std::uint64_t n = 0;
  std::string line;
  std::getline(in, line);
  std::istringstream head(line);
  head >> kind >> n;
  std::ostringstream rest;
  rest << in.rdbuf();
  std::string text = rest.str();
  while (!text.empty() && (text.back() == '\n' || text.back() == '\r')) text.pop_back();
  if (kind == "armed" && head) {
    s.kind = SafetyState::Kind::Armed;
    s.iteration = static_cast<std::uint32_t>(n);
  } else if (kind == "fault" && head) {
    s.kind = SafetyState::Kind::Fault;
    s.reason = static_cast<std::uint32_t>(n);
    s.text = text;
  } else {
    s.kind = SafetyState::Kind::Fault;
    s.text = "the safety record " + path_ + " is damaged (first line '" + line.substr(0, 40) + "')";
  }
  return s;
}

bool SafetyFile::sync_folder() {
  const int fd = ::open(folder_of(path_).c_str(), O_RDONLY | O_DIRECTORY);
  if (fd < 0 || ::fsync(fd) != 0) {
    error_ = "cannot sync the folder of " + path_ + ": " + std::strerror(errno);
    if (fd >= 0) ::close(fd);
    return false;
  }
  ::close(fd);
  return true;
}

bool SafetyFile::replace(const std::string& content) {
  const std::string tmp = path_ + ".tmp";
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) {
    error_ = "cannot write " + tmp + ": " + std::strerror(errno);
    return false;
  }
  const char* p = content.data();
  std::size_t left = content.size();
  while (left > 0) {
    const ssize_t w = ::write(fd, p, left);
    if (w < 0 && errno == EINTR) continue;
    if (w <= 0) {
      error_ = "cannot write " + tmp + ": " + std::strerror(errno);
      ::close(fd);
      return false;
    }
    p += w;
    left -= static_cast<std::size_t>(w);
  }
  if (::fsync(fd) != 0 || ::close(fd) != 0) {
    error_ = "cannot sync " + tmp + ": " + std::strerror(errno);
    return false;
  }
  if (std::rename(tmp.c_str(), path_.c_str()) != 0) {
    error_ = "cannot rename " + tmp + " to " + path_ + ": " + std::strerror(errno);
    return false;
  }
  present_ = true;
  return sync_folder();
}

bool SafetyFile::arm(std::uint32_t iteration) { return replace("armed " + std::to_string(iteration) + "\n"); }

bool SafetyFile::latch(std::uint32_t reason, const std::string& text) {
  return replace("fault " + std::to_string(reason) + "\n" + text + "\n");
}

bool SafetyFile::clear() {
  if (!present_) return true;
  if (std::remove(path_.c_str()) != 0 && errno != ENOENT) {
    error_ = "cannot remove " + path_ + ": " + std::strerror(errno);
    return false;
  }
  if (!sync_folder()) return false;
  present_ = false;
  return true;
}

}  // namespace pam::services
