// cli_helpers.h: running raster-render from a test: its exit code, stdout and stderr,
// fresh directories, and the check that a command line is refused with one line and
// nothing written.
#pragma once

#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

namespace cli_test {

namespace fs = std::filesystem;

struct CliResult {
  int code;
  std::string out, err;
};

inline std::string slurp(const fs::path& p) {
  std::ifstream f(p, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(f), {});
}

/// A fresh, empty directory per test (name unique within the test executable).
inline fs::path fresh_dir(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("rr_t_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

/// Runs raster-render with args (shell words) in directory cwd, capturing stdout and stderr.
inline CliResult run(const std::string& args, const fs::path& cwd = fs::temp_directory_path()) {
  static int n = 0;
  const fs::path tmp = fs::temp_directory_path();
  const std::string tag = std::to_string(::getpid()) + "_" + std::to_string(n++);
  const fs::path o = tmp / ("rr_out_" + tag), e = tmp / ("rr_err_" + tag);
  const std::string cmd = "cd '" + cwd.string() + "' && " + std::string(RASTER_RENDER_EXE) + " " + args + " >" +
                          o.string() + " 2>" + e.string() + " </dev/null";
  const int status = std::system(cmd.c_str());
  CliResult r{WIFEXITED(status) ? WEXITSTATUS(status) : -1, slurp(o), slurp(e)};
  fs::remove(o);
  fs::remove(e);
  return r;
}

inline int lines(const std::string& s) { return int(std::count(s.begin(), s.end(), '\n')); }

/// args fail: non-zero exit, exactly one stderr line holding needle, nothing on
/// stdout, nothing written in d (the working directory).
inline void expect_rejected(const std::string& args, const std::string& needle, const fs::path& d) {
  const CliResult r = run(args, d);
  EXPECT_NE(r.code, 0) << args;
  EXPECT_EQ(lines(r.err), 1) << args << " -> " << r.err;
  EXPECT_NE(r.err.find(needle), std::string::npos) << args << " -> " << r.err;
  EXPECT_TRUE(r.out.empty()) << args << " -> " << r.out;
  EXPECT_TRUE(fs::is_empty(d)) << args << ": something was written";
}

}  // namespace cli_test
