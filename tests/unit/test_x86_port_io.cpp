// The x86 port backend: claims exactly the declared regions, releases them on failure and on
// close, refuses accesses outside them, and explains EPERM and ENOSYS in plain words. The
// privileged calls go through a seam here; one test also makes the real calls, in a child
// process without privileges, and checks the message this machine produces.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <string>
#include <vector>

#include "firmware/app/rig_io.hpp"
#include "firmware/ports/x86_port_io.hpp"
#include "firmware/rig/rig.hpp"

namespace {
using namespace exo;
using exo::ports::PrivilegeOps;
using exo::ports::X86PortIo;

struct Call {
  unsigned long from, num;
  int on;
};
std::vector<Call> g_calls;
int g_fail_at = -1;  // index of the ioperm(on) call that fails
int g_errno = 0;
int g_on_calls = 0;

int fake_ioperm(unsigned long from, unsigned long num, int on) {
  g_calls.push_back({from, num, on});
  if (on && g_on_calls++ == g_fail_at) {
    errno = g_errno;
    return -1;
  }
  return 0;
}
int fake_iopl(int) {
  errno = ENOSYS;
  return -1;
}
constexpr PrivilegeOps kFake{&fake_ioperm, &fake_iopl};

std::string capture(X86PortIo& io, Status& st, std::span<const ports::Region> regions) {
  std::FILE* f = std::tmpfile();
  st = io.open(regions, f);
  std::rewind(f);
  std::string out;
  char buf[512];
  while (std::fgets(buf, sizeof buf, f)) out += buf;
  std::fclose(f);
  return out;
}

class X86PortIoTest : public ::testing::Test {
 protected:
  void SetUp() override {
    g_calls.clear();
    g_fail_at = -1;
    g_on_calls = 0;
  }
};

TEST_F(X86PortIoTest, ClaimsExactlyTheDeclaredRegionsAndReleasesThemOnClose) {
  X86PortIo io(kFake);
  Status st;
  EXPECT_EQ(capture(io, st, rig::kRegions), "");
  ASSERT_EQ(st, Status::kOk);
  ASSERT_EQ(g_calls.size(), rig::kRegions.size());
  for (std::size_t i = 0; i < rig::kRegions.size(); ++i) {
    EXPECT_EQ(g_calls[i].from, rig::kRegions[i].base);
    EXPECT_EQ(g_calls[i].num, rig::kRegions[i].extent);
    EXPECT_EQ(g_calls[i].on, 1);
  }
  // Accesses outside every region never reach the hardware.
  EXPECT_EQ(io.in16(0x3F8), 0xFFFF);
  io.out8(0x80, 1);
  io.out16(static_cast<ports::Port>(rig::kMioRegion.base + rig::kMioRegion.extent - 1), 0);  // straddles the end
  EXPECT_EQ(io.refused_accesses(), 3u);
  io.close();
  ASSERT_EQ(g_calls.size(), 2 * rig::kRegions.size());
  for (std::size_t i = 0; i < rig::kRegions.size(); ++i) EXPECT_EQ(g_calls[rig::kRegions.size() + i].on, 0);
  EXPECT_FALSE(io.is_open());
}

TEST_F(X86PortIoTest, EpermIsExplainedAndWhatWasClaimedIsReleased) {
  g_fail_at = 2;  // the third card fails
  g_errno = EPERM;
  X86PortIo io(kFake);
  Status st;
  const std::string msg = capture(io, st, rig::kRegions);
  EXPECT_EQ(st, Status::kNoPermission);
  EXPECT_NE(msg.find("permission denied"), std::string::npos) << msg;
  EXPECT_NE(msg.find("CAP_SYS_RAWIO"), std::string::npos) << msg;
  EXPECT_NE(msg.find("(EPERM)"), std::string::npos) << msg;
  EXPECT_NE(msg.find(rig::kRegions[2].card), std::string::npos) << msg;
  EXPECT_NE(msg.find("0x300-0x303"), std::string::npos) << msg;
  // Two claimed, the third refused, then the two released.
  ASSERT_EQ(g_calls.size(), 5u);
  EXPECT_EQ(g_calls[3].on, 0);
  EXPECT_EQ(g_calls[4].on, 0);
  EXPECT_FALSE(io.is_open());
  EXPECT_EQ(io.in8(rig::kMioRegion.base), 0xFF);  // nothing reachable after a failed open
}

TEST_F(X86PortIoTest, EnosysIsExplained) {
  g_fail_at = 0;
  g_errno = ENOSYS;
  X86PortIo io(kFake);
  Status st;
  const std::string msg = capture(io, st, rig::kRegions);
  EXPECT_EQ(st, Status::kUnsupported);
  EXPECT_NE(msg.find("no port I/O"), std::string::npos) << msg;
  EXPECT_NE(msg.find("(ENOSYS)"), std::string::npos) << msg;
}

TEST_F(X86PortIoTest, RegionAbove0x3ffNeedsIoplAndSaysSo) {
  const ports::Region high[] = {{0x1000, 0x10, "PCI card"}};
  X86PortIo io(kFake);
  Status st;
  const std::string msg = capture(io, st, high);
  EXPECT_EQ(st, Status::kUnsupported);  // the fake iopl says ENOSYS
  EXPECT_TRUE(g_calls.empty());         // ioperm is not used above 0x3ff
  EXPECT_NE(msg.find("0x1000-0x100f"), std::string::npos) << msg;
}

// The real system calls in a child process that has dropped root (if it had it): on this
// machine (no port I/O for unprivileged processes, or none at all in a container) open() must
// fail with a plain message naming EPERM or ENOSYS.
TEST(X86PortIoReal, UnprivilegedOpenFailsWithAPlainMessage) {
  int pipefd[2];
  ASSERT_EQ(pipe(pipefd), 0);
  const pid_t pid = fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    close(pipefd[0]);
    if (geteuid() == 0 && (setgid(65534) != 0 || setuid(65534) != 0)) _exit(10);
    std::FILE* f = fdopen(pipefd[1], "w");
    X86PortIo io;
    const Status st = io.open(rig::kRegions, f);
    std::fclose(f);
    _exit(st == Status::kNoPermission ? 1 : st == Status::kUnsupported ? 2 : st == Status::kOk ? 3 : 4);
  }
  close(pipefd[1]);
  std::string msg;
  char buf[512];
  ssize_t n;
  while ((n = read(pipefd[0], buf, sizeof buf)) > 0) msg.append(buf, static_cast<std::size_t>(n));
  close(pipefd[0]);
  int status = 0;
  ASSERT_EQ(waitpid(pid, &status, 0), pid);
  ASSERT_TRUE(WIFEXITED(status));
  const int code = WEXITSTATUS(status);
  ASSERT_NE(code, 10) << "could not drop privileges";
  ASSERT_TRUE(code == 1 || code == 2) << "exit " << code << ", message: " << msg;
  EXPECT_NE(msg.find(code == 1 ? "(EPERM)" : "(ENOSYS)"), std::string::npos) << msg;
  EXPECT_NE(msg.find(rig::kRegions[0].card), std::string::npos) << msg;
  std::printf("message on this machine: %s", msg.c_str());
}

// The rig's init over the backend when nothing it reaches answers (a backend that has claimed
// nothing refuses every access, reading all ones as an empty slot does): every card is named as
// not present, no access reaches a port, and init fails with the code the image maps to exit 5.
TEST(X86PortIoRig, InitOverRefusedPortsNamesEveryCardAndTouchesNoPort) {
  g_calls.clear();
  X86PortIo io(kFake);  // never opened: claims nothing
  app::RigIo rio;
  std::FILE* f = std::tmpfile();
  ASSERT_NE(f, nullptr);
  EXPECT_EQ(rio.init(io, f), Status::kNotPresent);
  std::rewind(f);
  std::string out;
  char buf[512];
  while (std::fgets(buf, sizeof buf, f)) out += buf;
  std::fclose(f);
  for (const auto& r : rig::kRegions) EXPECT_NE(out.find(std::string(r.card) + " at "), std::string::npos) << out;
  std::size_t lines = 0;
  for (std::size_t p = out.find("no card answers"); p != std::string::npos; p = out.find("no card answers", p + 1)) ++lines;
  EXPECT_EQ(lines, rig::kRegions.size()) << out;
  EXPECT_GT(io.refused_accesses(), 0u);
  EXPECT_TRUE(g_calls.empty());  // and no privilege was asked for
}

}  // namespace
