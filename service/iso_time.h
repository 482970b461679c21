#pragma once
// Timestamps of log records, jobs and model events: UTC, ISO-8601, milliseconds
// (2025-01-31T12:34:56.789Z), so that they sort as text and need no time zone to read.
#include <chrono>
#include <string>

namespace drcmpc::service {

std::string isoTime(std::chrono::system_clock::time_point t);
inline std::string isoTimeNow() { return isoTime(std::chrono::system_clock::now()); }

}  // namespace drcmpc::service
