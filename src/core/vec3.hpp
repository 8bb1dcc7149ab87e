// Small 3-vector used across modules. No physics here.
//
// Every operation is always inlined (FLUIDIZE_VEC_INLINE): the DEM kernels are compiled for two
// targets (baseline and x86-64-v3, dem/system.cpp), and GCC does not inline an ordinary function
// of the baseline target into the x86-64-v3 copy, so without the attribute each cross() and +=
// there was a call (perf on `fluidize bench dem`: 28 % of the DEM's time in those calls).
#pragma once

#include <cmath>

#define FLUIDIZE_VEC_INLINE [[gnu::always_inline]] constexpr

namespace fluidize {

struct Vec3 {
  double x = 0.0, y = 0.0, z = 0.0;

  constexpr Vec3() = default;
  FLUIDIZE_VEC_INLINE Vec3(double x_, double y_, double z_) : x(x_), y(y_), z(z_) {}

  FLUIDIZE_VEC_INLINE double& operator[](int i) { return i == 0 ? x : (i == 1 ? y : z); }
  FLUIDIZE_VEC_INLINE double operator[](int i) const { return i == 0 ? x : (i == 1 ? y : z); }

  FLUIDIZE_VEC_INLINE Vec3& operator+=(const Vec3& o) {
    x += o.x;
    y += o.y;
    z += o.z;
    return *this;
  }
  FLUIDIZE_VEC_INLINE Vec3& operator-=(const Vec3& o) {
    x -= o.x;
    y -= o.y;
    z -= o.z;
    return *this;
  }
  FLUIDIZE_VEC_INLINE Vec3& operator*=(double s) { x *= s; y *= s; z *= s; return *this; }
  FLUIDIZE_VEC_INLINE Vec3& operator/=(double s) { x /= s; y /= s; z /= s; return *this; }
};

FLUIDIZE_VEC_INLINE Vec3 operator+(Vec3 a, const Vec3& b) { return a += b; }
FLUIDIZE_VEC_INLINE Vec3 operator-(Vec3 a, const Vec3& b) { return a -= b; }
FLUIDIZE_VEC_INLINE Vec3 operator-(const Vec3& a) { return {-a.x, -a.y, -a.z}; }
FLUIDIZE_VEC_INLINE Vec3 operator*(Vec3 a, double s) { return a *= s; }
FLUIDIZE_VEC_INLINE Vec3 operator*(double s, Vec3 a) { return a *= s; }
FLUIDIZE_VEC_INLINE Vec3 operator/(Vec3 a, double s) { return a /= s; }

FLUIDIZE_VEC_INLINE double dot(const Vec3& a, const Vec3& b) {
  return a.x * b.x + a.y * b.y + a.z * b.z;
}
FLUIDIZE_VEC_INLINE Vec3 cross(const Vec3& a, const Vec3& b) {
  return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
}
FLUIDIZE_VEC_INLINE double norm2(const Vec3& a) { return dot(a, a); }
[[gnu::always_inline]] inline double norm(const Vec3& a) { return std::sqrt(norm2(a)); }

}  // namespace fluidize
