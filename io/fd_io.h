#pragma once
// Whole reads and writes on a file descriptor (a pipe or a socket): the loops that retry on
// EINTR and on short counts, and the one length-prefixed frame that the process pool
// (io/process_pool.h) and the service's worker processes speak.
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>

namespace drcmpc {

// false when the peer is gone (EOF, EPIPE) or on another error.
bool writeAll(int fd, const void* data, std::size_t n);
bool readAll(int fd, void* data, std::size_t n);

// A frame larger than this is a protocol error by default (a 16-obstacle plan response is about
// 20 KB, a study run's row a few KB).
inline constexpr std::uint32_t kMaxFrameBytes = 64u << 20;

// Frame: a 4-byte little-endian length, then the bytes, in one write call (a reader woken by a
// lone length would block again on the body, and on a busy machine the writer may not run again
// for milliseconds). false when the peer is gone or the bytes do not fit a frame.
bool writeFrame(int fd, std::string_view bytes);
// false on EOF, a read error, or a length above max_bytes.
bool readFrame(int fd, std::string& bytes, std::uint32_t max_bytes = kMaxFrameBytes);

}  // namespace drcmpc
