// SPDX-License-Identifier: Apache-2.0
#pragma once
//! A file written whole or not at all: the text goes to a temporary file of a unique name beside
//! the target (".NAME.tmp.XXXXXX", mkstemp: one per call, whatever the process or thread), which
//! is renamed over the target once written, flushed and closed. A failure removes it and names
//! the target; the old file, where there was one, stays as it was.

#include <filesystem>
#include <string_view>

namespace epclutch::io {

//! Writes `text` to `path` so (SimulationFailure "cannot write PATH: WHY; nothing was written").
void write_file_atomically(const std::filesystem::path& path, std::string_view text);

}  // namespace epclutch::io
