// The time stamps of the JSON records (run.json's updated_at_utc, an archive's archived_at_utc): UTC to
// the second in ISO 8601, "2026-12-24T16:44:22Z". Header-only, so that postproc, which reads the
// solver's headers but does not link the solver, writes the same format.
#pragma once

#include <ctime>
#include <string>

namespace polydem {

inline std::string utc_now() {
  const std::time_t now = std::time(nullptr);
  std::tm tm{};
  gmtime_r(&now, &tm);
  char text[32];
  std::strftime(text, sizeof text, "%Y-%m-%dT%H:%M:%SZ", &tm);
  return text;
}

}  // namespace polydem
