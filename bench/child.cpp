#include "bench/child.hpp"

#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <exception>

namespace hmps::bench {

ChildRun run_in_child(const std::function<nlohmann::json()>& body) {
  ChildRun run;
  int fds[2];
  if (pipe(fds) != 0) return run.error = "pipe failed", run;
  std::fflush(nullptr);
  const pid_t pid = fork();
  if (pid < 0) {
    close(fds[0]), close(fds[1]);
    return run.error = "fork failed", run;
  }
  if (pid == 0) {
    close(fds[0]);
    nlohmann::json out;
    try {
      out = {{"result", body()}};
    } catch (const std::exception& e) {
      out = {{"error", e.what()}};
    }
    const std::string s = out.dump();
    for (size_t done = 0; done < s.size();) {
      const ssize_t k = write(fds[1], s.data() + done, s.size() - done);
      if (k <= 0) _exit(1);
      done += static_cast<size_t>(k);
    }
    close(fds[1]);
    std::fflush(nullptr);
    _exit(0);
  }
  close(fds[1]);
  std::string text;
  char buf[4096];
  for (ssize_t k; (k = read(fds[0], buf, sizeof buf)) > 0;) text.append(buf, k);
  close(fds[0]);
  int status = 0;
  rusage ru{};
  wait4(pid, &status, 0, &ru);
  run.peak_rss_kb = ru.ru_maxrss;
  if (text.empty())
    return run.error = "the child process died (status " + std::to_string(status) + ")", run;
  const nlohmann::json j = nlohmann::json::parse(text);
  if (j.contains("error")) return run.error = j["error"].get<std::string>(), run;
  run.out = j["result"];
  return run;
}

}  // namespace hmps::bench
