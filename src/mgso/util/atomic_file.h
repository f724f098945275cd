#pragma once
// Files that are whole or absent after any stop. A writer killed at any instant (SIGKILL, a
// power loss) leaves either the file as it was or the complete new file under its name,
// never a truncated file that looks whole.
//
// How: the bytes go to an unnamed file in the target's folder (Linux O_TMPFILE), are
// flushed to the disk (fsync), linked under a hidden temporary name and renamed over the
// target (atomic within a file system); then the folder is synced so that the rename
// itself survives a power loss. Where the file system has no O_TMPFILE the temporary is a
// hidden named file from the start. Either way a kill can leave a hidden temporary
// ".<name>.tmp-<pid>" (for the microseconds between link and rename, or for the whole write
// without O_TMPFILE); RemoveStaleTemporaries deletes those of writers no longer running.

#include <filesystem>
#include <string_view>

namespace mgso {

// Replaces `path` with `bytes` atomically (see above). Throws InputError naming the path on
// failure (a missing or unwritable folder, a full disk); the old file is then untouched.
void WriteFileAtomic(const std::filesystem::path& path, std::string_view bytes);

// The hidden temporary name WriteFileAtomic uses for `path` in the process `pid`.
std::filesystem::path TemporaryNameFor(const std::filesystem::path& path, long pid);

// Deletes the temporaries of WriteFileAtomic in `folder` whose writer process is gone
// (killed while writing); returns how many. Those of running processes are kept.
int RemoveStaleTemporaries(const std::filesystem::path& folder);

}  // namespace mgso
