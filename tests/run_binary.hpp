#pragma once
// Runs one of the project's executables with stdout and stderr captured (end-to-end tests).
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

namespace form_test {

inline std::string slurp(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

struct RunResult {
  int code = -1;  // exit status; -1 when killed by a signal (a crash)
  std::string out, err;
};

// `binary ARGS` through the shell; the captures go to temp files named after `tag`.
inline RunResult run_binary(const std::string& binary, const std::string& args, const std::string& tag) {
  static int counter = 0;  // only the test thread calls this
  const std::filesystem::path base = std::filesystem::temp_directory_path() /
                                     (tag + "_" + std::to_string(::getpid()) + "_" + std::to_string(counter++));
  const std::string out = base.string() + ".out", err = base.string() + ".err";
  const std::string cmd = binary + " " + args + " > " + out + " 2> " + err;
  const int status = std::system(cmd.c_str());
  RunResult r;
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  r.out = slurp(out);
  r.err = slurp(err);
  std::filesystem::remove(out);
  std::filesystem::remove(err);
  return r;
}

}  // namespace form_test
