// hapticctl: the host tool (stub until the link issue lands).
#include <cstdio>
#include <cstring>

int main(int argc, char** argv) {
  if (argc < 2 || std::strcmp(argv[1], "--help") == 0) {
    std::printf("usage: hapticctl COMMAND [options]\n");
    return argc < 2 ? 2 : 0;
  }
  std::fprintf(stderr, "hapticctl: unknown command '%s'\n", argv[1]);
  return 2;
}
