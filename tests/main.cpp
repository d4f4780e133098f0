// The test runner: Catch2's own, except that a run fails when its filter matches no test case
// and a test case fails when it makes no assertion, so that no ctest entry can pass empty.
#define CATCH_CONFIG_RUNNER
#include <catch2/catch.hpp>

int main(int argc, char** argv) {
  Catch::Session session;
  if (const int rc = session.applyCommandLine(argc, argv); rc != 0) return rc;
  auto& config = session.configData();
  // listing (test discovery) is not a run: it must not fail for want of assertions
  if (!config.listTests && !config.listTestNamesOnly && !config.listTags)
    config.warnings = static_cast<Catch::WarnAbout::What>(
        config.warnings | Catch::WarnAbout::NoAssertions | Catch::WarnAbout::NoTests);
  return session.run();
}
