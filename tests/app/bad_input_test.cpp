// Bad input through `sheer` as a user runs it: every case exits non-zero with one line on stderr
// naming the file (and line where there is one), or works with a one-line warning; never a crash,
// a hang or an out-of-memory kill. The limits are in docs/robustness.md.
#include <gtest/gtest.h>

#include <cstdint>
#include <filesystem>

#include "base/image.h"
#include "test_support.h"

namespace sheer {
namespace {

using test::TempDir;
using test::WriteFile;

struct Outcome {
  int exit_code = -1;
  std::string err;  // stderr alone
};

// Runs build/sheer with stdout thrown away, keeping stderr.
Outcome Sheer(const std::string& arguments) {
  test::CommandResult r = test::RunCommand("{ '" + test::SheerBinary() + "' " + arguments + " 2>&1 >/dev/null; }");
  return {r.exit_code, r.output};
}

bool Contains(const std::string& text, const std::string& part) { return text.find(part) != std::string::npos; }

// Exactly one line, ended by a newline.
bool OneLine(const std::string& text) {
  return !text.empty() && text.back() == '\n' && text.find('\n') == text.size() - 1;
}

// A failure as the tool should report it: exit status 1 (bad input) or 2 (bad command line), one
// line on stderr containing `message`.
void ExpectOneLineError(const Outcome& o, const std::string& message, int exit_code = 1) {
  EXPECT_EQ(o.exit_code, exit_code) << o.err;
  EXPECT_TRUE(OneLine(o.err)) << o.err;
  EXPECT_TRUE(Contains(o.err, message)) << "expected '" << message << "' in: " << o.err;
}

// A folder with room.obj and room.mtl (a floor); returns its path.
std::string RoomDir() {
  std::string dir = TempDir();
  WriteFile(dir + "/room.obj", "mtllib room.mtl\nv -2 0 -2\nv 2 0 -2\nv 2 0 2\nv -2 0 2\nusemtl floor\nf 1 4 3 2\n");
  WriteFile(dir + "/room.mtl", "newmtl floor\nKd 0.5 0.5 0.5\n");
  return dir;
}

// `sheer render` of a scene.json beside the room.
Outcome RenderJson(const std::string& json, const std::string& options = "--settle 0") {
  std::string dir = RoomDir();
  WriteFile(dir + "/scene.json", json);
  return Sheer("render '" + dir + "/scene.json' --out '" + dir + "/out.png' " + options);
}

Outcome RenderObj(const std::string& name, const std::string& text) {
  std::string dir = TempDir();
  WriteFile(dir + "/" + name, text);
  return Sheer("render '" + dir + "/" + name + "' --width 16 --height 16 --out '" + dir + "/out.png'");
}

const char* kSquare = "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\n";

// Command-line options out of range

TEST(CmdBadInput, AbsurdResolutionOnTheCommandLine) {
  ExpectOneLineError(Sheer("render --width 100000 --out x.png"), "--width", 2);
  ExpectOneLineError(Sheer("render --width 100000 --out x.png"), "16384", 2);
  ExpectOneLineError(Sheer("render --height 0 --out x.png"), "--height", 2);
  ExpectOneLineError(Sheer("bench --width 100000 --frames 1"), "--width", 2);
}

TEST(CmdBadInput, AbsurdTraceDepthOnTheCommandLine) {
  ExpectOneLineError(Sheer("render --depth 1000 --out x.png"), "--depth", 2);
  ExpectOneLineError(Sheer("render --depth -1 --out x.png"), "--depth", 2);
  ExpectOneLineError(Sheer("bench --depth 1000 --frames 1"), "--depth", 2);
}

TEST(CmdBadInput, NonFiniteNumbersOnTheCommandLine) {
  ExpectOneLineError(Sheer("render --exposure nan --out x.png"),
                     "--exposure: must be a finite number in [1e-06, 1e+06], got nan", 2);
  ExpectOneLineError(Sheer("render --exposure inf --out x.png"), "--exposure", 2);
  ExpectOneLineError(Sheer("render --settle nan --out x.png"), "--settle: must be a finite number in [0, 600], got nan",
                     2);
}

TEST(CmdBadInput, AnimationFarBeyondTheLastFrameIsRejected) {
  // Every frame before A is simulated: a huge A would run for days
  ExpectOneLineError(Sheer("render --frames 2000000000:2000000001 --out x.png"), "B <= 1000000");
  ExpectOneLineError(Sheer("render --frames 0:99999999999999999999 --out x.png"), "--frames takes A:B");
}

TEST(CmdBadInput, AbsurdCurtainGridForBench) {
  ExpectOneLineError(Sheer("bench --curtain 10000x10000 --frames 1"),
                     "--curtain: columns and rows must be in [2, 2048]");
  ExpectOneLineError(Sheer("bench --curtain 1x1 --frames 1"), "--curtain: columns and rows must be in [2, 2048]");
  ExpectOneLineError(Sheer("bench --curtain 0x-5 --frames 1"), "--curtain");
  ExpectOneLineError(Sheer("bench --curtain lots --frames 1"), "--curtain takes COLUMNSxROWS");
}

TEST(CmdBadInput, UnknownOptionAndMissingValue) {
  ExpectOneLineError(Sheer("render --widht 10"), "--widht", 2);
  ExpectOneLineError(Sheer("render --width"), "--width", 2);
  ExpectOneLineError(Sheer("render --width ten"), "--width", 2);
}

// Scene JSON

TEST(CmdBadInput, SceneWithAbsurdResolution) {
  ExpectOneLineError(RenderJson(R"({"obj": "room.obj", "render": {"width": 100000}})"),
                     "scene.json: render.width must be in [1, 16384], got 100000");
  ExpectOneLineError(RenderJson(R"({"obj": "room.obj", "render": {"height": 0}})"),
                     "scene.json: render.height must be in [1, 16384], got 0");
  ExpectOneLineError(RenderJson(R"({"obj": "room.obj", "render": {"width": -32}})"),
                     "scene.json: render.width must be in [1, 16384], got -32");
}

TEST(CmdBadInput, SceneWithTraceDepth1000IsRejectedAndDepth0Renders) {
  ExpectOneLineError(RenderJson(R"({"obj": "room.obj", "render": {"trace_depth": 1000}})"),
                     "scene.json: render.trace_depth must be in [0, 64], got 1000");
  Outcome zero = RenderJson(R"({"obj": "room.obj", "render": {"width": 8, "height": 8, "trace_depth": 0}})");
  EXPECT_EQ(zero.exit_code, 0) << zero.err;
  EXPECT_EQ(zero.err, "");
}

TEST(CmdBadInput, SceneWithDeepestTraceDepthFinishes) {
  // Every surface a mirror, facing mirrors: the deepest depth the command line allows stays bounded
  std::string dir = RoomDir();
  WriteFile(dir + "/room.mtl", "newmtl floor\nKd 0 0 0\nKs 1 1 1\nillum 3\n");
  WriteFile(dir + "/room.obj",
            "mtllib room.mtl\nusemtl floor\nv -2 0 -2\nv 2 0 -2\nv 2 0 2\nv -2 0 2\n"
            "v -2 3 -2\nv 2 3 -2\nv 2 3 2\nv -2 3 2\nf 1 4 3 2\nf 5 6 7 8\n");
  WriteFile(dir + "/scene.json",
            R"({"obj": "room.obj", "render": {"width": 16, "height": 16},
                "camera": {"position": [0, 1.5, 0.5], "target": [0, 0, 0]}})");
  Outcome o = Sheer("render '" + dir + "/scene.json' --depth 64 --out '" + dir + "/out.png'");
  EXPECT_EQ(o.exit_code, 0) << o.err;
  EXPECT_EQ(o.err, "");
  EXPECT_EQ(ReadPng(dir + "/out.png").width, 16);
}

TEST(CmdBadInput, CurtainOf10000By10000ParticlesIsRejected) {
  ExpectOneLineError(RenderJson(R"({"obj": "room.obj", "curtain": {"columns": 10000, "rows": 10000}})"),
                     "scene.json: curtain.columns must be in [2, 2048], got 10000");
  ExpectOneLineError(RenderJson(R"({"obj": "room.obj", "curtain": {"rows": 10000}})"),
                     "scene.json: curtain.rows must be in [2, 2048], got 10000");
}

TEST(CmdBadInput, CurtainOf1By1ParticleIsRejected) {
  ExpectOneLineError(RenderJson(R"({"obj": "room.obj", "curtain": {"columns": 1, "rows": 1}})"),
                     "scene.json: curtain.columns must be in [2, 2048], got 1");
}

TEST(CmdBadInput, SmallestCurtainRenders) {
  Outcome o =
      RenderJson(R"({"obj": "room.obj", "curtain": {"columns": 2, "rows": 2}, "render": {"width": 8, "height": 8}})",
                 "--settle 0.5");
  EXPECT_EQ(o.exit_code, 0) << o.err;
  EXPECT_EQ(o.err, "");
}

TEST(CmdBadInput, SceneWithWrongTypesAndNegativeSizes) {
  ExpectOneLineError(RenderJson(R"({"obj": "room.obj", "render": {"width": "wide"}})"),
                     "scene.json: render.width must be a number, got a string");
  ExpectOneLineError(RenderJson(R"({"obj": 7})"), "scene.json: obj must be a string");
  ExpectOneLineError(RenderJson(R"({"obj": "room.obj", "curtain": {"width": -2}})"),
                     "scene.json: curtain.width must be in (0, 100], got -2");
}

TEST(CmdBadInput, SceneNamingAMissingObj) { ExpectOneLineError(RenderJson(R"({"obj": "absent.obj"})"), "absent.obj"); }

TEST(CmdBadInput, EmptyTruncatedAndBinarySceneFiles) {
  ExpectOneLineError(RenderJson(""), "scene.json");
  ExpectOneLineError(RenderJson("{\"obj\": \"room.obj\",\n \"render\": {\"width\": 3"), "scene.json:2:");
  std::string garbage;
  uint32_t x = 99;
  for (int i = 0; i < 4096; ++i) {
    x = x * 1664525u + 1013904223u;
    garbage += char(x >> 24);
  }
  ExpectOneLineError(RenderJson(garbage), "scene.json");
}

TEST(CmdBadInput, SceneThatIsAFolderOrOfUnknownType) {
  std::string dir = TempDir();
  std::filesystem::create_directories(dir + "/folder.json");
  ExpectOneLineError(Sheer("render '" + dir + "/folder.json' --out x.png"), "folder.json: cannot open scene file");
  ExpectOneLineError(Sheer("render '" + WriteFile(dir + "/notes.txt", "hello") + "' --out x.png"),
                     "unknown scene file type");
}

// OBJ files

TEST(CmdBadInput, EmptyObj) { ExpectOneLineError(RenderObj("empty.obj", ""), "empty.obj: no triangles"); }

TEST(CmdBadInput, BinaryGarbageObj) {
  ExpectOneLineError(RenderObj("garbage.obj", test::GarbageBytes(65536)), "garbage.obj:");
}

TEST(CmdBadInput, TruncatedObj) {
  ExpectOneLineError(RenderObj("cut.obj", "v 0 0 0\nv 1 0 0\nv 1 1"), "cut.obj:3: vertex needs 3 coordinates");
  ExpectOneLineError(RenderObj("cut2.obj", std::string(kSquare) + "f 1 2"), "cut2.obj:5: face needs at least 3");
}

TEST(CmdBadInput, NonFiniteVertexNamesFileAndLine) {
  ExpectOneLineError(RenderObj("nan.obj", "v 0 0 0\nv 1 nan 0\nv 0 1 0\nf 1 2 3\n"),
                     "nan.obj:2: non-finite number 'nan' in vertex");
  ExpectOneLineError(RenderObj("inf.obj", "v 0 0 0\nv 1 0 -inf\nv 0 1 0\nf 1 2 3\n"), "inf.obj:2: non-finite");
  ExpectOneLineError(RenderObj("big.obj", "v 0 0 0\nv 1 0 1e39\nv 0 1 0\nf 1 2 3\n"), "big.obj:2: non-finite");
}

TEST(CmdBadInput, HugeZeroAndOutOfRangeIndices) {
  ExpectOneLineError(RenderObj("huge.obj", std::string(kSquare) + "f 1 2 4294967296\n"),
                     "huge.obj:5: face index 4294967296 out of range (4 vertices)");
  ExpectOneLineError(RenderObj("zero.obj", std::string(kSquare) + "f 0 1 2\n"), "zero.obj:5: face index 0 is invalid");
  ExpectOneLineError(RenderObj("far.obj", std::string(kSquare) + "f 1 2 3\nf 1 2 -9\n"),
                     "far.obj:6: face index -9 out of range (4 vertices)");
}

TEST(CmdBadInput, BinaryTruncatedAndNonFiniteMtl) {
  auto render = [](const std::string& mtl) {
    std::string dir = TempDir();
    WriteFile(dir + "/m.mtl", mtl);
    WriteFile(dir + "/a.obj", "mtllib m.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nusemtl a\nf 1 2 3\n");
    return Sheer("render '" + dir + "/a.obj' --width 4 --height 4 --out '" + dir + "/out.png'");
  };
  ExpectOneLineError(render(std::string("newmtl a\nKd 1 1 1\n\x0e\x00\x01", 21)), "m.mtl:3: binary data");
  ExpectOneLineError(render("newmtl a\nKd 0.5 0."), "m.mtl:2: Kd takes 1 or 3 numbers, got 2");
  ExpectOneLineError(render("newmtl a\nKd nan 1 1\n"), "m.mtl:2: non-finite number 'nan' in Kd");
}

TEST(CmdBadInput, ModelsTooSmallOrTooLargeForFloatsWarn) {
  // The same square, 1e-9, 1 and 1e12 units across: only the first and last are out of float range
  auto square = [](const char* s) {
    return std::string("v 0 0 0\nv ") + s + " 0 0\nv " + s + " " + s + " 0\nv 0 " + s + " 0\nf 1 2 3 4\n";
  };
  Outcome tiny = RenderObj("tiny.obj", square("1e-9"));
  EXPECT_EQ(tiny.exit_code, 0) << tiny.err;
  EXPECT_TRUE(OneLine(tiny.err) && Contains(tiny.err, "tiny.obj: the model is 1e-09 units across")) << tiny.err;
  Outcome unit = RenderObj("unit.obj", square("1"));
  EXPECT_EQ(unit.exit_code, 0) << unit.err;
  EXPECT_EQ(unit.err, "");
  Outcome huge = RenderObj("huge.obj", square("1e12"));
  EXPECT_EQ(huge.exit_code, 0) << huge.err;
  EXPECT_TRUE(OneLine(huge.err) && Contains(huge.err, "huge.obj: the model is 1e+12 units across")) << huge.err;
}

TEST(CmdBadInput, AMillionDegenerateTrianglesRenderWithOneWarning) {
  std::string text = "v -1 -1 0\nv 1 -1 0\nv 0 1 0\nf 1 2 3\n";
  const std::string degenerate = "f 1 1 2\n";
  text.reserve(text.size() + 1000000 * degenerate.size());
  for (int i = 0; i < 1000000; ++i) text += degenerate;
  Outcome o = RenderObj("million.obj", text);
  EXPECT_EQ(o.exit_code, 0) << o.err;
  EXPECT_TRUE(OneLine(o.err)) << o.err;
  EXPECT_TRUE(Contains(o.err, "million.obj")) << o.err;
  EXPECT_TRUE(Contains(o.err, "dropped 1000000 degenerate face(s)")) << o.err;
}

}  // namespace
}  // namespace sheer
