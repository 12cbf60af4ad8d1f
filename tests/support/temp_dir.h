#pragma once
// A fresh temporary directory for one test (the real SQLite file, a web root), removed with
// everything in it when the test ends. The one TempDir of every test binary.
#include <filesystem>
#include <fstream>
#include <random>
#include <string>

namespace rollout::test {

class TempDir {
 public:
  TempDir() {
    std::random_device rd;
    path_ = std::filesystem::temp_directory_path() /
            ("rollout_test_" + std::to_string(rd()) + "_" + std::to_string(rd()));
    std::filesystem::create_directories(path_);
  }
  ~TempDir() {
    std::error_code ec;
    std::filesystem::remove_all(path_, ec);
  }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;

  const std::filesystem::path& path() const { return path_; }
  // The path of a file in the directory (not created).
  std::string file(const std::string& name) const { return (path_ / name).string(); }
  // Writes `content` to a file, creating its parent directories.
  void Write(const std::string& relative, const std::string& content) const {
    const auto p = path_ / relative;
    std::filesystem::create_directories(p.parent_path());
    std::ofstream(p, std::ios::binary) << content;
  }

 private:
  std::filesystem::path path_;
};

}  // namespace rollout::test
