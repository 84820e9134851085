#pragma once
// Files are written whole or not at all: content goes to a temporary file beside the target, is flushed and
// then renamed over it (rename(2) is atomic within one file system), so a crash never leaves a half-written file.
#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>

namespace auger::io {

/// Writes `content` to `path` atomically. Creates missing parent directories. Throws IoError naming the path.
void write_file_atomic(const std::filesystem::path& path, std::string_view content);

/// Reads a whole file, refusing files larger than `max_bytes`. Throws IoError (missing/unreadable) or
/// InputError (too large).
std::string read_file(const std::filesystem::path& path, std::size_t max_bytes = 64u << 20);

/// Creates `dir` (and parents) and checks it is writable by creating and removing a probe file, so long jobs fail
/// before they start, not after. With `min_free_bytes` > 0 it also refuses a file system with less space free.
/// Throws IoError naming the directory and the fix.
void ensure_writable_directory(const std::filesystem::path& dir, std::uintmax_t min_free_bytes = 0);

}  // namespace auger::io
