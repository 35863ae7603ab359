// Writing a whole file so that a reader never sees half of it: into
// PATH.tmp, then renamed over PATH.
#pragma once

#include <filesystem>
#include <string>

namespace facet {

enum class Durability {
  kRenameOnly,  // atomic for readers; after a power cut PATH may hold the old or (rarely) no data
  kSynced,      // the data reaches the disk before the rename, and the rename before returning
};

// Throws InputError naming `path` when it cannot be written; the temporary
// file is then removed and an existing file at `path` is left as it was.
void writeFileAtomically(const std::filesystem::path& path, const std::string& text,
                         Durability durability = Durability::kRenameOnly);

}  // namespace facet
