#include <gtest/gtest.h>

#include "core/vec3.hpp"

using fluidize::Vec3;

TEST(Vec3, CrossIsOrthogonalAndRightHanded) {
  const Vec3 a{1.0, 2.0, 3.0}, b{-2.0, 0.5, 4.0};
  const Vec3 c = fluidize::cross(a, b);
  EXPECT_NEAR(fluidize::dot(c, a), 0.0, 1e-14) << "a x b is orthogonal to a";
  EXPECT_NEAR(fluidize::dot(c, b), 0.0, 1e-14) << "a x b is orthogonal to b";
  const Vec3 z = fluidize::cross(Vec3{1, 0, 0}, Vec3{0, 1, 0});
  EXPECT_DOUBLE_EQ(z.z, 1.0) << "e_x x e_y = e_z";
  // |a x b|^2 = |a|^2 |b|^2 - (a.b)^2 (Lagrange's identity)
  EXPECT_NEAR(fluidize::norm2(c),
              fluidize::norm2(a) * fluidize::norm2(b) - fluidize::dot(a, b) * fluidize::dot(a, b), 1e-12)
      << "Lagrange identity";
}
