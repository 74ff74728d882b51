// The command-line tests' runner: a shell command or the genu binary (GENU_BINARY, set by
// tests/CMakeLists.txt) with its output and exit code, and the bad-input check.
#pragma once

#include <gtest/gtest.h>
#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <string>
#include <vector>

namespace genu::test {

struct CommandResult {
  int exit_code;
  std::string output;  // stdout and stderr
};

// Runs a shell command, capturing stdout and stderr.
inline CommandResult Shell(const std::string& command_line) {
  const std::string command = command_line + " 2>&1";
  FILE* pipe = popen(command.c_str(), "r");
  std::string out;
  std::array<char, 4096> buffer;
  while (size_t n = fread(buffer.data(), 1, buffer.size(), pipe)) out.append(buffer.data(), n);
  const int status = pclose(pipe);
  // A command killed by a signal reads as minus the signal, never as an exit code.
  return {WIFEXITED(status) ? WEXITSTATUS(status) : -WTERMSIG(status), out};
}

inline CommandResult Genu(const std::string& args) {
  return Shell(std::string(GENU_BINARY) + " " + args);
}

// Bad input: exit code 2 and every one of `mentions` in the output.
inline void ExpectBadInput(const std::string& args, const std::vector<std::string>& mentions) {
  const CommandResult r = Genu(args);
  EXPECT_EQ(r.exit_code, 2) << args << "\n" << r.output;
  for (const std::string& m : mentions) {
    EXPECT_NE(r.output.find(m), std::string::npos) << "'" << m << "' missing for " << args << ":\n"
                                                   << r.output;
  }
}

}  // namespace genu::test
