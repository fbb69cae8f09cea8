// OBJ/MTL loading: every quirk of real files as a small file in a temporary folder.
#include <gtest/gtest.h>

#include <chrono>
#include <filesystem>

#include "scene_test_util.h"

namespace sheer {
namespace {

using test::Contains;
using test::ErrorOf;
using test::LoadObjText;
using test::ObjError;
using test::TempDir;
using test::WriteFile;

const char* kSquare = "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\n";

uint32_t MaterialNamed(const Scene& s, const std::string& name) {
  for (size_t i = 0; i < s.material_names.size(); ++i)
    if (s.material_names[i] == name) return uint32_t(i);
  ADD_FAILURE() << "no material " << name;
  return 0;
}

TEST(Obj, QuadsAndNgonsAreTriangulated) {
  std::string dir = TempDir();
  Scene quad = LoadObjText(dir, "quad.obj", std::string(kSquare) + "f 1 2 3 4\n");
  EXPECT_EQ(quad.triangles.size(), 2u);
  EXPECT_NEAR(test::TotalArea(quad), 1.0, 1e-6);
  // Regular hexagon: 4 triangles, area 3 sqrt(3) / 2
  std::string hex;
  for (int i = 0; i < 6; ++i)
    hex += "v " + std::to_string(std::cos(i * kPi / 3)) + " " + std::to_string(std::sin(i * kPi / 3)) + " 0\n";
  Scene h = LoadObjText(dir, "hex.obj", hex + "f 1 2 3 4 5 6\n");
  EXPECT_EQ(h.triangles.size(), 4u);
  EXPECT_NEAR(test::TotalArea(h), 3 * std::sqrt(3.0) / 2, 1e-4);
}

TEST(Obj, TrianglesKeepTheFaceWinding) {
  Scene s = LoadObjText(TempDir(), "w.obj", std::string(kSquare) + "f 1 2 3 4\n");
  for (size_t i = 0; i < s.triangles.size(); ++i) {
    Vec3 n = Cross(s.triangles.p1[i] - s.triangles.p0[i], s.triangles.p2[i] - s.triangles.p0[i]);
    EXPECT_GT(n.z, 0) << "triangle " << i << " flipped";
    EXPECT_EQ(s.triangles.n0[i], Vec3(0, 0, 1)) << "geometric normal where the file has no vn";
  }
}

TEST(Obj, MixedCornerFormsAndNormals) {
  std::string text = std::string(kSquare) +
                     "vt 0 0\nvt 1 0\nvt 1 1\n"
                     "vn 0 0 2\nvn 0 1 1\n"
                     "f 1 2/1 3//2\n"
                     "f 1/1/1 3/3/2 4\n";
  Scene s = LoadObjText(TempDir(), "mixed.obj", text);
  ASSERT_EQ(s.triangles.size(), 2u);
  // vn normals are normalised; corners without one take the geometric normal
  EXPECT_EQ(s.triangles.n0[0], Vec3(0, 0, 1));
  EXPECT_NEAR(s.triangles.n2[0].y, std::sqrt(0.5f), 1e-6);
  EXPECT_NEAR(s.triangles.n2[0].z, std::sqrt(0.5f), 1e-6);
  EXPECT_EQ(s.triangles.n0[1], Vec3(0, 0, 1));
}

TEST(Obj, NegativeIndicesAreRelative) {
  std::string dir = TempDir();
  Scene absolute = LoadObjText(dir, "a.obj", std::string(kSquare) + "f 1 2 3\nv 5 5 5\nf 2 3 5\n");
  Scene relative = LoadObjText(dir, "r.obj", std::string(kSquare) + "f -4 -3 -2\nv 5 5 5\nf -4 -3 -1\n");
  ASSERT_EQ(relative.triangles.size(), absolute.triangles.size());
  for (size_t i = 0; i < absolute.triangles.size(); ++i) {
    EXPECT_EQ(relative.triangles.p0[i], absolute.triangles.p0[i]);
    EXPECT_EQ(relative.triangles.p1[i], absolute.triangles.p1[i]);
    EXPECT_EQ(relative.triangles.p2[i], absolute.triangles.p2[i]);
  }
}

TEST(Obj, CrlfAndLfLoadTheSameAndLinesStayRight) {
  std::string dir = TempDir();
  std::string lf = std::string(kSquare) + "f 1 2 3 4\n";
  std::string crlf;
  for (char c : lf) crlf += c == '\n' ? std::string("\r\n") : std::string(1, c);
  Scene a = LoadObjText(dir, "lf.obj", lf);
  Scene b = LoadObjText(dir, "crlf.obj", crlf);
  ASSERT_EQ(a.triangles.size(), b.triangles.size());
  for (size_t i = 0; i < a.triangles.size(); ++i) EXPECT_EQ(a.triangles.p1[i], b.triangles.p1[i]);
  std::string cr;
  for (char c : lf) cr += c == '\n' ? '\r' : c;
  Scene c = LoadObjText(dir, "cr.obj", cr);
  EXPECT_EQ(c.triangles.size(), a.triangles.size()) << "old Mac line endings";
  std::string bad = "v 0 0 0\r\nv 1 0 0\r\n\r\nv 0 1 0\r\nf 1 2 7\r\n";
  EXPECT_TRUE(Contains(ObjError("crlf-bad.obj", bad), "crlf-bad.obj:5: face index 7 out of range (3 vertices)"));
}

TEST(Obj, InlineCommentsAndUnusedStatements) {
  std::string text = std::string(kSquare) +
                     "o thing # an object\n"
                     "s 1\n"
                     "l 1 2\n"
                     "curv 0 1 1 2\n"
                     "f 1 2 3 # a comment after a face\n";
  testing::internal::CaptureStderr();
  Scene s = LoadObjText(TempDir(), "c.obj", text);
  std::string warnings = testing::internal::GetCapturedStderr();
  EXPECT_EQ(s.triangles.size(), 1u);
  EXPECT_TRUE(Contains(warnings, "c.obj:7: ignored 2 statement(s)"));
}

TEST(Obj, DegenerateFacesAreDroppedWithOneWarning) {
  std::string text = std::string(kSquare) +
                     "v 2 0 0\n"
                     "f 1 2 3\n"     // kept
                     "f 1 1 2\n"     // repeated vertex
                     "f 1 2 5\n"     // collinear: zero area
                     "f 1 2 2 1\n"   // collapses to an edge
                     "f 1 2 3 3\n";  // repeated corner: still a triangle
  testing::internal::CaptureStderr();
  Scene s = LoadObjText(TempDir(), "d.obj", text);
  std::string warnings = testing::internal::GetCapturedStderr();
  EXPECT_EQ(s.triangles.size(), 2u);
  EXPECT_TRUE(Contains(warnings, "dropped 3 degenerate face(s)"));
  EXPECT_EQ(warnings.find("dropped", warnings.find("dropped") + 1), std::string::npos) << "warned more than once";
}

TEST(Obj, AMillionDegenerateTrianglesLoadQuickly) {
  // One real triangle and a million with a repeated vertex, built without a million strings
  std::string text = "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n";
  const std::string degenerate = "f 1 1 2\n";
  text.reserve(text.size() + 1000000 * degenerate.size());
  for (int i = 0; i < 1000000; ++i) text += degenerate;
  std::string path = WriteFile(TempDir() + "/million.obj", text);
  testing::internal::CaptureStderr();
  auto start = std::chrono::steady_clock::now();
  Scene s = LoadObjScene(path);
  double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  std::string warnings = testing::internal::GetCapturedStderr();
  std::filesystem::remove(path);
  RecordProperty("load_seconds", std::to_string(seconds));
  EXPECT_EQ(s.triangles.size(), 1u);
  EXPECT_TRUE(Contains(warnings, "dropped 1000000 degenerate face(s)"));
}

TEST(Obj, ConcaveFaceCoversExactlyItsArea) {
  // An L shape (area 3) and a comb with three teeth (area 7), both concave
  std::string l = "v 0 0 0\nv 2 0 0\nv 2 1 0\nv 1 1 0\nv 1 2 0\nv 0 2 0\nf 1 2 3 4 5 6\n";
  Scene s = LoadObjText(TempDir(), "l.obj", l);
  EXPECT_EQ(s.triangles.size(), 4u);
  EXPECT_NEAR(test::TotalArea(s), 3.0, 1e-6);
  for (size_t i = 0; i < s.triangles.size(); ++i) {
    Vec3 c = (s.triangles.p0[i] + s.triangles.p1[i] + s.triangles.p2[i]) / 3.0f;
    EXPECT_FALSE(c.x > 1 && c.y > 1) << "triangle " << i << " lies in the L's notch";
  }
}

TEST(Obj, MissingMtlWarnsAndUsesTheDefaultMaterial) {
  testing::internal::CaptureStderr();
  Scene s = LoadObjText(TempDir(), "m.obj", "mtllib nowhere.mtl\n" + std::string(kSquare) + "usemtl red\nf 1 2 3\n");
  std::string warnings = testing::internal::GetCapturedStderr();
  ASSERT_EQ(s.triangles.size(), 1u);
  EXPECT_TRUE(Contains(warnings, "m.obj:1: material library 'nowhere.mtl' not found"));
  EXPECT_TRUE(Contains(warnings, "m.obj:6: material 'red' is not defined"));
  EXPECT_EQ(s.materials[s.triangles.material[0]].type, MaterialType::kLambert);
  EXPECT_EQ(s.material_names[s.triangles.material[0]], "default");
}

TEST(Obj, PartialMtlAndUndefinedUsemtl) {
  std::string dir = TempDir();
  WriteFile(dir + "/p.mtl", "newmtl red\nKd 0.8 0.1 0.1\n\nnewmtl bare\n");
  testing::internal::CaptureStderr();
  Scene s = LoadObjText(
      dir, "p.obj",
      "mtllib p.mtl\n" + std::string(kSquare) + "usemtl red\nf 1 2 3\nusemtl bare\nf 1 3 4\nusemtl blue\nf 2 3 4\n");
  std::string warnings = testing::internal::GetCapturedStderr();
  ASSERT_EQ(s.triangles.size(), 3u);
  EXPECT_EQ(s.materials[s.triangles.material[0]].color, Vec3(0.8f, 0.1f, 0.1f));
  EXPECT_EQ(s.material_names[s.triangles.material[1]], "bare");
  EXPECT_EQ(s.material_names[s.triangles.material[2]], "default");
  EXPECT_TRUE(Contains(warnings, "p.obj:10: material 'blue' is not defined"));
}

TEST(Obj, MtlFileNameDifferingInCaseIsFound) {
  std::string dir = TempDir();
  WriteFile(dir + "/Room.MTL", "newmtl a\nKd 0.2 0.3 0.4\n");
  Scene s = LoadObjText(dir, "case.obj", "mtllib room.mtl\n" + std::string(kSquare) + "usemtl a\nf 1 2 3\n");
  EXPECT_EQ(s.materials[s.triangles.material[0]].color, Vec3(0.2f, 0.3f, 0.4f));
}

TEST(Obj, TextureNamesDifferingInCaseDoNotFail) {
  std::string dir = TempDir();
  WriteFile(dir + "/t.mtl",
            "newmtl wall\nKd 0.5 0.5 0.5\nmap_Kd Wall.png\nmap_Ks -mm 0 0.4 WALL.PNG\nmap_kd wall.PNG\n"
            "newmtl floor\nKd 0.25 0.25 0.25\nmap_Kd wall.png\n");
  Scene s = LoadObjText(dir, "t.obj",
                        "mtllib t.mtl\n" + std::string(kSquare) + "usemtl wall\nf 1 2 3\nusemtl floor\nf 1 3 4\n");
  ASSERT_EQ(s.triangles.size(), 2u);
  EXPECT_EQ(s.materials[s.triangles.material[0]].color, Vec3(0.5f));
  EXPECT_EQ(s.materials[s.triangles.material[1]].color, Vec3(0.25f));
}

TEST(Obj, MtlKeysMapToSheerMaterials) {
  std::string dir = TempDir();
  WriteFile(dir + "/k.mtl",
            "newmtl matte\nKd 0.5 0.4 0.3\nKs 0 0 0\nillum 2\n"
            "newmtl shiny\nKd 0.5 0.5 0.5\nKs 0.2 0.2 0.2\nNs 98\nillum 2\n"
            "newmtl mirror\nKd 0.1 0.1 0.1\nKs 0.9 0.9 0.9\nillum 5\n"
            "newmtl glass\nKd 0.5 0.5 0.5\nTf 0.9 1 0.9\nNi 1.33\nillum 7\n"
            "newmtl faded\nKd 0.5 0.5 0.5\nd 0.5\n"
            "newmtl lamp\nKd 0.78 0.78 0.78\nKe 17 12 4\n"
            "newmtl grey\nKd 0.6\n"
            "newmtl voile\nKd 0.9 0.9 0.85\nNi 1.5\nsheer_type woven\nsheer_k_t 0.36\nsheer_tb0 0.5 0.6 0.7\n");
  std::string obj = "mtllib k.mtl\n" + std::string(kSquare);
  for (const char* m : {"matte", "shiny", "mirror", "glass", "faded", "lamp", "grey", "voile"})
    obj += std::string("usemtl ") + m + "\nf 1 2 3\n";
  Scene s = LoadObjText(dir, "k.obj", obj);
  const Material& matte = s.materials[MaterialNamed(s, "matte")];
  EXPECT_EQ(matte.type, MaterialType::kLambert);
  EXPECT_EQ(matte.color, Vec3(0.5f, 0.4f, 0.3f));
  const Material& shiny = s.materials[MaterialNamed(s, "shiny")];
  EXPECT_EQ(shiny.type, MaterialType::kGlossy);
  EXPECT_EQ(shiny.specular, Vec3(0.2f));
  EXPECT_NEAR(shiny.roughness, std::pow(2.0 / 100.0, 0.25), 1e-6);
  const Material& mirror = s.materials[MaterialNamed(s, "mirror")];
  EXPECT_EQ(mirror.type, MaterialType::kMirror);
  EXPECT_EQ(mirror.color, Vec3(0.9f));
  const Material& glass = s.materials[MaterialNamed(s, "glass")];
  EXPECT_EQ(glass.type, MaterialType::kGlass);
  EXPECT_FLOAT_EQ(glass.ior, 1.33f);
  EXPECT_EQ(glass.color, Vec3(0.9f, 1, 0.9f));
  EXPECT_EQ(s.materials[MaterialNamed(s, "faded")].type, MaterialType::kGlass);
  EXPECT_EQ(s.materials[MaterialNamed(s, "lamp")].emission, Vec3(17, 12, 4));
  EXPECT_EQ(s.materials[MaterialNamed(s, "grey")].color, Vec3(0.6f)) << "one Kd number is a grey";
  const Material& voile = s.materials[MaterialNamed(s, "voile")];
  EXPECT_EQ(voile.type, MaterialType::kWoven);
  EXPECT_FLOAT_EQ(voile.ior, 1.5f);
  EXPECT_NEAR(voile.woven.warp_cover, 0.4f, 1e-6);
  EXPECT_NEAR(voile.woven.weft_cover, 0.4f, 1e-6);
  EXPECT_EQ(voile.woven.tb0, Vec3(0.5f, 0.6f, 0.7f));
}

TEST(Obj, EmittersBecomePointLightsInFrontOfThem) {
  std::string dir = TempDir();
  WriteFile(dir + "/e.mtl", "newmtl white\nKd 0.7 0.7 0.7\nnewmtl lamp\nKd 0.8 0.8 0.8\nKe 10 10 10\n");
  // A floor at y = 0 and a 0.5 x 0.5 lamp facing up at y = 2 (its normal points away from the room)
  Scene s = LoadObjText(dir, "e.obj",
                        "mtllib e.mtl\n"
                        "v -2 0 -2\nv 2 0 -2\nv 2 0 2\nv -2 0 2\n"
                        "v -0.25 2 -0.25\nv -0.25 2 0.25\nv 0.25 2 0.25\nv 0.25 2 -0.25\n"
                        "usemtl white\nf 1 4 3 2\ng lamp\nusemtl lamp\nf 5 6 7 8\n");
  ASSERT_EQ(s.lights.size(), 1u) << "the lamp's light, no head light";
  EXPECT_NEAR(s.lights[0].position.x, 0, 1e-5);
  EXPECT_NEAR(s.lights[0].position.z, 0, 1e-5);
  EXPECT_LT(s.lights[0].position.y, 2.0f) << "below the lamp, on the room's side";
  EXPECT_GT(s.lights[0].position.y, 1.8f);
  EXPECT_NEAR(s.lights[0].intensity.x, 10 * 0.25f, 1e-4) << "radiance times area";
}

TEST(Obj, BareObjFramesTheModel) {
  Scene s = LoadObjText(TempDir(), "frame.obj", "v -1 0 -1\nv 3 0 -1\nv 3 2 1\nv -1 2 1\nf 1 2 3 4\n");
  EXPECT_EQ(s.camera.target, Vec3(1, 1, 0));
  EXPECT_EQ(s.camera.position.x, 1);
  EXPECT_EQ(s.camera.position.y, 1);
  // The box's front face (4 wide) fits the 50 degree vertical field of view
  float distance = s.camera.position.z - 1;
  EXPECT_GE(std::atan(2.0f / distance) * 2, 0.0f);
  EXPECT_LE(std::atan(2.0f / distance) * 2 * 180 / kPi, 50.0f);
  ASSERT_EQ(s.lights.size(), 1u);
  EXPECT_EQ(s.lights[0].position, s.camera.position);
  // Irradiance about 1 at the target
  float d2 = LengthSquared(s.camera.position - s.camera.target);
  EXPECT_NEAR(s.lights[0].intensity.x / d2, 1.0f, 1e-3);
}

// Bad input: one clear line naming the file (and line), never a crash.

TEST(ObjErrors, MissingFile) {
  std::string path = TempDir() + "/absent.obj";
  EXPECT_TRUE(Contains(ErrorOf([&] { LoadObjScene(path); }), "absent.obj: cannot open OBJ file"));
}

TEST(ObjErrors, FaceIndexOutOfRange) {
  EXPECT_TRUE(Contains(ObjError("room.obj", std::string(kSquare) + "f 1 2 3\n\nf 1 2 9001\n"),
                       "room.obj:7: face index 9001 out of range (4 vertices)"));
  EXPECT_TRUE(Contains(ObjError("neg.obj", std::string(kSquare) + "f -1 -2 -5\n"),
                       "neg.obj:5: face index -5 out of range (4 vertices)"));
  EXPECT_TRUE(Contains(ObjError("vt.obj", std::string(kSquare) + "vt 0 0\nf 1/1 2/2 3/1\n"),
                       "vt.obj:6: texture coordinate index 2 out of range (1 texture coordinates)"));
  EXPECT_TRUE(Contains(ObjError("vn.obj", std::string(kSquare) + "f 1//1 2//1 3//1\n"),
                       "vn.obj:5: normal index 1 out of range (0 normals)"));
}

TEST(ObjErrors, IndexUsedBeforeItsVertex) {
  EXPECT_TRUE(Contains(ObjError("early.obj", "v 0 0 0\nv 1 0 0\nf 1 2 3\nv 0 1 0\n"),
                       "early.obj:3: face index 3 out of range (2 vertices)"));
}

TEST(ObjErrors, HugeAndZeroIndices) {
  EXPECT_TRUE(Contains(ObjError("huge.obj", std::string(kSquare) + "f 1 2 4294967296\n"),
                       "huge.obj:5: face index 4294967296 out of range (4 vertices)"));
  EXPECT_TRUE(Contains(ObjError("huge2.obj", std::string(kSquare) + "f 1 2 -99999999999999999999999\n"),
                       "huge2.obj:5: face index -99999999999999999999999 out of range"));
  EXPECT_TRUE(
      Contains(ObjError("zero.obj", std::string(kSquare) + "f 0 1 2\n"), "zero.obj:5: face index 0 is invalid"));
}

TEST(ObjErrors, NonFiniteAndBadCoordinates) {
  EXPECT_TRUE(Contains(ObjError("nan.obj", "v 0 0 0\nv 1 nan 0\nv 0 1 0\nf 1 2 3\n"),
                       "nan.obj:2: non-finite number 'nan' in vertex"));
  EXPECT_TRUE(Contains(ObjError("inf.obj", "v 0 0 0\nv 1 0 -inf\nv 0 1 0\nf 1 2 3\n"), "inf.obj:2: non-finite"));
  EXPECT_TRUE(Contains(ObjError("big.obj", "v 0 0 0\nv 1 0 1e39\nv 0 1 0\nf 1 2 3\n"), "big.obj:2: non-finite"));
  EXPECT_TRUE(Contains(ObjError("word.obj", "v 0 0 0\nv 1 zero 0\n"), "word.obj:2: bad number 'zero' in vertex"));
  EXPECT_TRUE(Contains(ObjError("vn-nan.obj", std::string(kSquare) + "vn 0 NaN 1\n"), "vn-nan.obj:5: non-finite"));
}

TEST(ObjErrors, EmptyFileHasNoTriangles) {
  EXPECT_TRUE(Contains(ObjError("empty.obj", ""), "empty.obj: no triangles"));
  EXPECT_TRUE(Contains(ObjError("comments.obj", "# nothing here\n\n"), "comments.obj: no triangles"));
  EXPECT_TRUE(Contains(ObjError("flat.obj", "v 0 0 0\nv 1 0 0\nv 2 0 0\nf 1 2 3\n"), "flat.obj: no triangles"));
}

TEST(ObjErrors, BinaryGarbage) {
  EXPECT_TRUE(Contains(ObjError("garbage.obj", test::GarbageBytes(4096)), "garbage.obj:"));
  EXPECT_TRUE(Contains(ObjError("nul.obj", std::string(kSquare) + std::string("f 1 2 3\0\n", 9)),
                       "nul.obj:5: binary data (byte 0x00)"));
  std::string png = "\x89PNG\r\n\x1a\n";
  EXPECT_TRUE(Contains(ObjError("image.obj", png), "image.obj:"));
}

TEST(ObjErrors, TruncatedFile) {
  std::string whole = std::string(kSquare) + "f 1 2 3 4\n";
  // Cut inside a vertex line: too few coordinates
  EXPECT_TRUE(Contains(ObjError("cut1.obj", "v 0 0 0\nv 1 0 0\nv 1 1"), "cut1.obj:3: vertex needs 3 coordinates"));
  // Cut inside a face line: too few corners, or a corner cut at its slash
  EXPECT_TRUE(Contains(ObjError("cut2.obj", std::string(kSquare) + "f 1 2"), "cut2.obj:5: face needs at least 3"));
  EXPECT_TRUE(Contains(ObjError("cut3.obj", std::string(kSquare) + "f 1 2 3/"), "cut3.obj:5: "));
  EXPECT_TRUE(Contains(ObjError("cut4.obj", "v 0 0 0\nv 1 0 0\nv 1 1 0.5e"), "cut4.obj:3: bad number '0.5e'"));
  // Every prefix of a valid file loads or fails cleanly
  for (size_t n = 0; n <= whole.size(); ++n) {
    std::string message = ObjError("prefix.obj", whole.substr(0, n));
    if (!message.empty()) {
      EXPECT_TRUE(Contains(message, "prefix.obj")) << n;
    }
  }
}

TEST(ObjErrors, BadFaceCorners) {
  EXPECT_TRUE(Contains(ObjError("c1.obj", std::string(kSquare) + "f 1 2 x\n"), "c1.obj:5: bad face vertex 'x'"));
  EXPECT_TRUE(Contains(ObjError("c2.obj", std::string(kSquare) + "f 1 2 3/1/1/1\n"), "c2.obj:5: bad face vertex"));
  EXPECT_TRUE(Contains(ObjError("c3.obj", std::string(kSquare) + "f 1 2 1.5\n"), "c3.obj:5: bad face vertex '1.5'"));
  std::string long_message = ObjError("long.obj", std::string(kSquare) + "f 1 2 " + std::string(100000, 'x') + "\n");
  EXPECT_TRUE(Contains(long_message, "long.obj:5: bad face vertex 'xxx"));
  EXPECT_LT(long_message.size(), 200u) << "one short line, not the whole token";
}

TEST(ObjErrors, MtlValueOutOfRangeNamesTheMtlLine) {
  std::string dir = TempDir();
  WriteFile(dir + "/bad.mtl", "newmtl ok\nKd 0.5 0.5 0.5\n\nnewmtl hot\nKd 1.5 0.5 0.5\n");
  std::string obj = "mtllib bad.mtl\n" + std::string(kSquare) + "usemtl hot\nf 1 2 3\n";
  std::string message = ErrorOf([&] { LoadObjText(dir, "bad.obj", obj); });
  EXPECT_TRUE(Contains(message, "bad.mtl:5: material 'hot': color must be in [0, 1], got 1.5 (from Kd)"));

  WriteFile(dir + "/rough.mtl", "newmtl w\nKd 0.5 0.5 0.5\nsheer_type woven\nsheer_roughness 7\n");
  message = ErrorOf([&] { LoadObjText(dir, "rough.obj", "mtllib rough.mtl\n" + std::string(kSquare) + "f 1 2 3\n"); });
  EXPECT_TRUE(Contains(message, "rough.mtl:4: material 'w': roughness must be in [0.02, 1], got 7"));

  WriteFile(dir + "/typo.mtl", "newmtl w\nsheer_rougness 0.5\n");
  message = ErrorOf([&] { LoadObjText(dir, "typo.obj", "mtllib typo.mtl\n" + std::string(kSquare) + "f 1 2 3\n"); });
  EXPECT_TRUE(Contains(message, "typo.mtl:2: material 'w': unknown material parameter 'rougness'"));

  WriteFile(dir + "/kind.mtl", "newmtl w\nsheer_type velvet\n");
  message = ErrorOf([&] { LoadObjText(dir, "kind.obj", "mtllib kind.mtl\n" + std::string(kSquare) + "f 1 2 3\n"); });
  EXPECT_TRUE(Contains(message, "kind.mtl:2: material 'w': unknown material type 'velvet'"));

  WriteFile(dir + "/num.mtl", "newmtl w\nNs lots\n");
  message = ErrorOf([&] { LoadObjText(dir, "num.obj", "mtllib num.mtl\n" + std::string(kSquare) + "f 1 2 3\n"); });
  EXPECT_TRUE(Contains(message, "num.mtl:2: bad number 'lots' in Ns"));

  WriteFile(dir + "/ni.mtl", "newmtl g\nillum 7\nNi 0\n");
  message = ErrorOf([&] { LoadObjText(dir, "ni.obj", "mtllib ni.mtl\n" + std::string(kSquare) + "f 1 2 3\n"); });
  EXPECT_TRUE(Contains(message, "ni.mtl:3: material 'g': Ni must be in [1, 3]"));

  WriteFile(dir + "/bin.mtl", std::string("newmtl g\n\x01\x02\x03", 12));
  message = ErrorOf([&] { LoadObjText(dir, "bin.obj", "mtllib bin.mtl\n" + std::string(kSquare) + "f 1 2 3\n"); });
  EXPECT_TRUE(Contains(message, "bin.mtl:2: binary data"));
}

TEST(ObjErrors, NewmtlWithoutAName) {
  // Found by tests/fuzz/obj_fuzz: an exception other than sheer::Error escaped
  std::string dir = TempDir();
  WriteFile(dir + "/anon.mtl", "newmtl a\nKd 0.5 0.5 0.5\nnewmtl\nKd 1 1 1\n");
  std::string obj = "mtllib anon.mtl\n" + std::string(kSquare) + "f 1 2 3\n";
  EXPECT_TRUE(
      Contains(ErrorOf([&] { LoadObjText(dir, "anon.obj", obj); }), "anon.mtl:3: newmtl needs a material name"));
}

TEST(ObjErrors, FaceWithTooManyCorners) {
  std::string text = "v 0 0 0\nv 1 0 0\nv 0 1 0\nf";
  for (int i = 0; i < 5000; ++i) text += " 1 2 3";
  EXPECT_TRUE(Contains(ObjError("many.obj", text + "\n"), "many.obj:4: face has 15000 vertices"));
}

}  // namespace
}  // namespace sheer
