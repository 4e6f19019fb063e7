// Options that come before the command: hapticctl [--link SPEC] [--json] COMMAND ...
// --link defaults to $HAPTICCTL_LINK.
#pragma once
#include <string>

namespace hapticctl {

struct Globals {
  std::string link;
  bool json = false;
};
Globals& globals();
// The link spec or a thrown std::runtime_error asking for --link.
const std::string& require_link();

}  // namespace hapticctl
