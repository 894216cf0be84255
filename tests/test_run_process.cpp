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

// GatedProcess: the plotting child started before the study, drawing only on the go-ahead (issue #12).
using rclrc_cli::GatedProcess;

TEST(GatedProcess, TheChildReadsTheGoAheadAndItsStatusIsReturned) {
  // The child exits 7 only if its first stdin line is "go", 3 otherwise (or at end of input).
  GatedProcess p({"/bin/sh", "-c", "read l && [ \"$l\" = go ] && exit 7; exit 3"});
  EXPECT_EQ(p.release(), 7);
  EXPECT_THROW(p.release(), std::logic_error);  // once only
}

TEST(GatedProcess, ArgumentsArePassedVerbatim) {
  GatedProcess p({"/usr/bin/test", "a b", "=", "a b"});
  EXPECT_EQ(p.release(), 0);
}

TEST(GatedProcess, AChildThatHasExitedDoesNotKillTheParentOnTheGoAhead) {
  // No SIGPIPE: the go-ahead to a closed socket fails quietly and the child's own status comes back.
  GatedProcess p({"/bin/sh", "-c", "exit 5"});
  EXPECT_EQ(runProcess({"/bin/sleep", "0.2"}), 0);  // let it exit first
  EXPECT_EQ(p.release(), 5);
}

TEST(GatedProcess, CancelEndsAChildThatWouldWaitForever) {
  const std::filesystem::path dir = std::filesystem::temp_directory_path() / "rclrc_gated_process_test";
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  const std::string marker = (dir / "drew").string();
  {
    // Ignores the end of input and would draw after a minute: cancel must end it, not wait for it (one process,
    // so that nothing of it outlives the signal).
    GatedProcess p({"/usr/bin/python3", "-c", "import sys, time; time.sleep(60); open(sys.argv[1], 'w')", marker});
    p.cancel();
    p.cancel();  // idempotent
    EXPECT_THROW(p.release(), std::logic_error);
  }
  {
    GatedProcess p({"/bin/sh", "-c", "read l; touch " + marker});  // the destructor cancels too
  }
  EXPECT_FALSE(std::filesystem::exists(marker));
  std::filesystem::remove_all(dir);
}

TEST(GatedProcess, AProgramThatCannotStartThrowsNamingIt) {
  try {
    GatedProcess p({"/nonexistent/rclrc_plotter", "x"});
    FAIL() << "no exception";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/rclrc_plotter: cannot start"), std::string::npos) << e.what();
  }
  EXPECT_THROW(GatedProcess({}), std::invalid_argument);
}
