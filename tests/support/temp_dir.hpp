#pragma once
// A private temporary directory (mkdtemp: mode 0700, a fresh name under $TMPDIR or /tmp), removed
// with its contents when the test ends. Never a fixed shared path.
#include <cstdlib>
#include <filesystem>
#include <stdexcept>
#include <string>

namespace mimic::test {

class TempDir {
 public:
  explicit TempDir(const std::string& prefix = "mimic-test") {
    const char* t = std::getenv("TMPDIR");
    std::string tmpl =
        std::string(t != nullptr && *t != '\0' ? t : "/tmp") + "/" + prefix + "-XXXXXX";
    if (mkdtemp(tmpl.data()) == nullptr) throw std::runtime_error("mkdtemp " + tmpl);
    path_ = tmpl;
  }
  ~TempDir() {
    std::error_code ec;
    std::filesystem::remove_all(path_, ec);
  }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  const std::string& path() const { return path_; }

 private:
  std::string path_;
};

}  // namespace mimic::test
