// How a check's child process that ends badly is reported: the sanitizer's finding, however long
// its report, and an exit that is not a crash.
#include "isolation.hpp"

#include <gtest/gtest.h>

#include <unistd.h>

#include <cstdio>
#include <string>

namespace {

using imrl::conformance::detail::child_outcome;
using imrl::conformance::detail::run_in_child;
using namespace std::chrono_literals;

/// The actual text of a check whose child, calling the plugin's step(7), prints `report` to stderr
/// and exits with status 1, as a sanitizer does.
std::string actual_after(const std::string& report) {
  const child_outcome out = run_in_child("demo.check", "the demo finishes", 5s, [&]() -> child_outcome {
    imrl::conformance::detail::note_call("step(7)");
    std::fputs(report.c_str(), stderr);
    std::fflush(stderr);
    ::_exit(1);
  });
  EXPECT_EQ(out.result.result, imrl::conformance::verdict::fail);
  return out.result.actual;
}

TEST(Isolation, ASanitizersFindingIsNamedFromTheFirstLineOfItsReport) {
  EXPECT_EQ(actual_after("==7==ERROR: AddressSanitizer: SEGV on unknown address 0x000000000000\n    #0 0x1 in f()\n"
                         "SUMMARY: AddressSanitizer: SEGV x.cpp:12:16 in f()\n"),
            "the check's process was stopped by AddressSanitizer (SEGV on unknown address 0x000000000000) in "
            "step(7)");
}

TEST(Isolation, WhenALongReportLosesItsFirstLineItsSummaryNamesTheFinding) {
  std::string report = "==7==ERROR: AddressSanitizer: SEGV on unknown address 0x000000000000\n";
  for (int frame = 0; frame < 400; ++frame)
    report += "    #" + std::to_string(frame) + " 0x555be838b59a in a_long_frame_of_a_deep_stack(int) x.cpp:1:1\n";
  report += "SUMMARY: AddressSanitizer: SEGV x.cpp:12:16 in f()\n==7==ABORTING\n";
  EXPECT_EQ(actual_after(report),
            "the check's process was stopped by AddressSanitizer (SEGV x.cpp:12:16 in f()) in step(7)");
}

TEST(Isolation, AnExitWithoutAReportIsAnEarlyExit) {
  EXPECT_EQ(actual_after("goodbye\n"), "the check's process exited with status 1 in step(7), before the check "
                                       "finished");
}

} // namespace
