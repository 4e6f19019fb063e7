// hapticctl sub-commands. Each lives in its own cmd_<name>.cpp and is listed in main.cpp's table.
// A command returns the process exit code: 0 success, 1 failure reported, 2 usage error.
#pragma once

namespace hapticctl {

using CommandFn = int (*)(int argc, char** argv);  // argv[0] is the command name

struct Command {
  const char* name;
  CommandFn fn;
  const char* summary;
};

}  // namespace hapticctl
