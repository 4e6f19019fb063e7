// A generated section of a committed doc, between "<!-- tag:begin -->" and "<!-- tag:end -->":
// with EXO_REGEN_DOCS set the test writes it, otherwise the doc must already hold it (a stale
// doc fails and names the make target that regenerates it). Run from the repository root.
#pragma once
#include <gtest/gtest.h>

#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>

namespace exo::test {

inline bool replace_between(std::string& doc, const std::string& tag, const std::string& body) {
  const std::string b = "<!-- " + tag + ":begin -->\n", e = "<!-- " + tag + ":end -->";
  const auto i = doc.find(b), j = doc.find(e);
  if (i == std::string::npos || j == std::string::npos || j < i) return false;
  doc.replace(i + b.size(), j - i - b.size(), body);
  return true;
}

inline void check_generated_section(const std::string& path, const std::string& tag, const std::string& body,
                                    const std::string& make_target) {
  std::ifstream in(path);
  ASSERT_TRUE(in) << "run from the repository root";
  std::stringstream ss;
  ss << in.rdbuf();
  const std::string doc = ss.str();
  std::string fresh = doc;
  ASSERT_TRUE(replace_between(fresh, tag, body)) << path << " lacks the " << tag << " markers";
  if (std::getenv("EXO_REGEN_DOCS")) {
    std::ofstream(path) << fresh;
    return;
  }
  EXPECT_EQ(doc, fresh) << path << " is stale: make " << make_target;
}

}  // namespace exo::test
