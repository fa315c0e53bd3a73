// Where betamu's programs find the data they ship with: the default vehicle
// file, the scenarios and the DBC (docs/install.md, "Where the programs find
// their data"). Nothing is compiled in as an absolute path, so an installed
// prefix can be moved and a build tree never points into its source tree at
// run time.
#pragma once

#include <string>

namespace betamu::config {

/// The data directory: $BETAMU_DATA_DIR when it is set and not empty, else
/// DIR/BETAMU_DATA_FROM_BIN (normally DIR/../share/betamu), DIR being the
/// directory of the running executable as /proc/self/exe names it. An
/// installation has it as PREFIX/share/betamu; a build tree has
/// BUILD/share/betamu, whose entries are links to the source tree's config/
/// folders (made at configure time), for its bin/ and tests/ alike.
std::string data_dir();

}  // namespace betamu::config
