// Helpers shared by the scene tests.
#pragma once

#include <gtest/gtest.h>

#include <functional>
#include <string>

#include "base/error.h"
#include "scene/load.h"
#include "test_support.h"

namespace sheer::test {

// The message of the sheer::Error that f throws, or "" when it throws none.
inline std::string ErrorOf(const std::function<void()>& f) {
  try {
    f();
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

// Whether text contains part, showing both where it does not.
inline ::testing::AssertionResult Contains(const std::string& text, const std::string& part) {
  if (text.find(part) != std::string::npos) return ::testing::AssertionSuccess();
  return ::testing::AssertionFailure() << "\"" << text << "\" does not contain \"" << part << "\"";
}

// Writes text as dir/name and loads it as a bare OBJ.
inline Scene LoadObjText(const std::string& dir, const std::string& name, const std::string& text) {
  return LoadObjScene(WriteFile(dir + "/" + name, text));
}

inline std::string ObjError(const std::string& name, const std::string& text) {
  std::string dir = TempDir();
  return ErrorOf([&] { LoadObjText(dir, name, text); });
}

inline double TriangleArea(const Scene& s, size_t i) {
  const Triangles& t = s.triangles;
  return 0.5 * Length(Cross(t.p1[i] - t.p0[i], t.p2[i] - t.p0[i]));
}

inline double TotalArea(const Scene& s) {
  double a = 0;
  for (size_t i = 0; i < s.triangles.size(); ++i) a += TriangleArea(s, i);
  return a;
}

}  // namespace sheer::test
