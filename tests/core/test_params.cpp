#include <gtest/gtest.h>

#include <limits>

#include "core/params.hpp"

using namespace fluidize;

TEST(ParamSpec, HalfOpenIntervalRule) {
  const auto p = real_param("injection.aperture", "-", 0.1, 0.0, 1.0, "a* = a/l", true, false);
  EXPECT_EQ(p.rule(), "must be a finite number in (0, 1]");
  EXPECT_FALSE(p.accepts(0.0)) << "open lower end excludes 0";
  EXPECT_TRUE(p.accepts(1.0)) << "closed upper end includes 1";
  EXPECT_FALSE(p.accepts(std::numeric_limits<double>::quiet_NaN())) << "NaN is refused";
  EXPECT_FALSE(p.accepts(std::numeric_limits<double>::infinity())) << "inf is refused";
}

TEST(ParamSpec, MarkdownListsEveryKey) {
  const ParamSection contact{"contact", "Contact law", {real_param("contact.young", "Pa", 1e7, 0, 1e12, "E", true),
                                                        string_param("contact.model", "cundall", {"cundall"}, "law")}};
  const auto md = schema_markdown({&contact});
  EXPECT_NE(md.find("`contact.young`"), std::string::npos);
  EXPECT_NE(md.find("one of cundall"), std::string::npos);
  EXPECT_NE(md.find("| Pa |"), std::string::npos);
}
