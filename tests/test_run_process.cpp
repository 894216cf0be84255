// apps/run_process: the CLI's child processes run without a shell (issue 13, item 2).
#include <gtest/gtest.h>

#include <filesystem>
#include <stdexcept>
#include <string>

#include "run_process.hpp"

using rclrc_cli::runProcess;

TEST(RunProcess, ReturnsTheChildsExitStatus) {
  EXPECT_EQ(runProcess({"/bin/true"}), 0);
  EXPECT_EQ(runProcess({"/bin/false"}), 1);
  EXPECT_EQ(runProcess({"/bin/sh", "-c", "exit 42"}), 42);
}

TEST(RunProcess, ASignalGives128PlusItsNumber) { EXPECT_EQ(runProcess({"/bin/sh", "-c", "kill -9 $$"}), 128 + 9); }

TEST(RunProcess, ArgumentsArePassedVerbatimWithoutAShell) {
  // The issue's --out: with a shell, the quote closes the argument and `touch` runs.
  const std::filesystem::path dir = std::filesystem::temp_directory_path() / "rclrc_run_process_test";
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  const std::string marker = (dir / "PWNED").string();
  const std::string evil = "x'; touch " + marker + "; echo '";
  EXPECT_EQ(runProcess({"/usr/bin/test", evil, "=", evil}), 0);  // one argument, compared as written
  EXPECT_EQ(runProcess({"/usr/bin/test", "$HOME", "=", "$HOME"}), 0);
  EXPECT_EQ(runProcess({"/usr/bin/test", "a b", "=", "a"}), 1);  // no word splitting
  EXPECT_FALSE(std::filesystem::exists(marker));
  std::filesystem::remove_all(dir);
}

TEST(RunProcess, AProgramThatCannotStartThrowsNamingIt) {
  try {
    runProcess({"/nonexistent/rclrc_plotter", "x"});
    FAIL() << "no exception";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/rclrc_plotter: cannot start"), std::string::npos) << e.what();
  }
  EXPECT_THROW(runProcess({"python3"}), std::runtime_error);  // a path, PATH is not searched
  EXPECT_THROW(runProcess({}), std::invalid_argument);
}
