#pragma once

// The shared secret of `uamp serve --token-file` and of the clients that talk to such a server
// (`uamp bench --endpoint --token-file`): README, "Access control".

#include <string>

namespace uamp::cli {

/// Reads the token in `path`: the file's content without trailing white space, one line, not
/// empty. Returns false and a sentence in `error` otherwise. Warns on stderr when users other
/// than the owner may read the file.
bool ReadTokenFile(const std::string& path, std::string* token, std::string* error);

}  // namespace uamp::cli
