// Writing output files safely (scenes/output.h) and the command line's checks of its
// inputs (scenes/validate.h): a full disk, a name at the length limit, symbolic
// links, file modes, SIGINT/SIGTERM during a sequence, and bad options and inputs
// that must be reported in one line before anything is written.
#include <OpenImageIO/imagebuf.h>
#include <OpenImageIO/imageio.h>
#include <fcntl.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/mount.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <string>
#include <thread>
#include <vector>

#include "scenes/bump.h"
#include "scenes/env.h"
#include "scenes/output.h"
#include "scenes/validate.h"

namespace {

namespace fs = std::filesystem;

/// A fresh directory per test.
fs::path fresh_dir(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("rr_output_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

std::string slurp(const fs::path& p) {
  std::ifstream f(p, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(f), {});
}

void put(const fs::path& p, const std::string& bytes) {
  std::ofstream f(p, std::ios::binary);
  f << bytes;
}

/// Names in d (recursively) that look like temp files of any writer.
std::vector<std::string> temp_files(const fs::path& d) {
  std::vector<std::string> out;
  if (!fs::is_directory(d)) return out;
  for (const auto& e : fs::recursive_directory_iterator(d)) {
    const std::string n = e.path().filename().string();
    if (n.rfind(".rr-", 0) == 0 || n.find(".tmp") != std::string::npos) out.push_back(e.path().string());
  }
  return out;
}

/// A frame of noise (does not compress: a large PNG), with float planes.
scenes::FrameImage noise_image(int w, int h) {
  scenes::FrameImage img(w, h, true);
  uint32_t s = 12345;
  for (auto& p : img.rgba8) p = (s = s * 1664525u + 1013904223u);
  for (size_t i = 0; i < img.rgba32f.size(); ++i) img.rgba32f[i] = float(i % 251) / 251.f;
  for (size_t i = 0; i < img.depth.size(); ++i) img.depth[i] = float(i % 97) / 97.f;
  img.depth_range = {0.1, 1000.0};
  return img;
}

/// Whether p is a complete image of the given size (every pixel decodes).
bool reads_completely(const fs::path& p, int w, int h) {
  auto in = OIIO::ImageInput::open(p.string());
  if (!in) {
    (void)OIIO::geterror();
    return false;
  }
  const OIIO::ImageSpec spec = in->spec();
  std::vector<float> px(size_t(spec.width) * spec.height * spec.nchannels);
  const bool ok = in->read_image(0, 0, 0, spec.nchannels, OIIO::TypeDesc::FLOAT, px.data());
  if (!ok) (void)in->geterror();
  return ok && spec.width == w && spec.height == h;
}

struct CliResult {
  int code;
  std::string out, err;
};

/// Runs raster-render with the given arguments, capturing stdout and stderr.
CliResult run_cli(const std::string& args) {
  static int n = 0;
  const fs::path dir = fs::temp_directory_path();
  const fs::path o = dir / ("rr_oout_" + std::to_string(::getpid()) + "_" + std::to_string(n));
  const fs::path e = dir / ("rr_oerr_" + std::to_string(::getpid()) + "_" + std::to_string(n++));
  const std::string cmd =
      std::string(RASTER_RENDER_EXE) + " " + args + " >" + o.string() + " 2>" + e.string() + " </dev/null";
  const int status = std::system(cmd.c_str());
  CliResult r{WIFEXITED(status) ? WEXITSTATUS(status) : -1, slurp(o), slurp(e)};
  fs::remove(o);
  fs::remove(e);
  return r;
}

/// Mounts a tmpfs of `size` on d; false when not permitted (not root, a container).
bool mount_tmpfs(const fs::path& d, const char* size) {
  return ::mount("tmpfs", d.c_str(), "tmpfs", 0, (std::string("size=") + size).c_str()) == 0;
}

}  // namespace

// The disk-full fault hook: the write fails at any byte; the old file stays as it
// was, no temp file is left, the message is one line naming the file and ENOSPC.
TEST(Output, FullDiskKeepsTheOldFileAndLeavesNoTemp) {
  const fs::path d = fresh_dir("full");
  const scenes::FrameImage img = noise_image(64, 32);
  for (const char* name : {"a.png", "a.exr"}) {
    const fs::path p = d / name;
    put(p, "keep");
    for (long long budget : {0LL, 1LL, 100LL, 4000LL}) {
      scenes::set_write_fault_after(budget);
      try {
        scenes::write_image(p.string(), img);
        ADD_FAILURE() << name << " budget " << budget << ": no exception";
      } catch (const std::runtime_error& e) {
        const std::string m = e.what();
        EXPECT_NE(m.find("cannot write '" + p.string() + "'"), std::string::npos) << m;
        EXPECT_NE(m.find("No space left on device"), std::string::npos) << m;
        EXPECT_EQ(m.find('\n'), std::string::npos) << m;
      }
      scenes::set_write_fault_after(-1);
      EXPECT_EQ(slurp(p), "keep") << name << " budget " << budget;
      EXPECT_TRUE(temp_files(d).empty()) << temp_files(d).front();
    }
    scenes::write_image(p.string(), img);
    EXPECT_TRUE(reads_completely(p, 64, 32)) << name;
  }
  fs::remove_all(d);
}

// The same on a real full file system (a tmpfs of 8 KiB), where the kernel reports
// ENOSPC; skipped where mounting is not permitted.
TEST(Output, FullTmpfsKeepsTheOldFileAndLeavesNoTemp) {
  const fs::path d = fresh_dir("tmpfs");
  if (!mount_tmpfs(d, "8k")) {
    fs::remove_all(d);
    GTEST_SKIP() << "cannot mount a tmpfs here (" << std::strerror(errno) << ")";
  }
  const scenes::FrameImage img = noise_image(128, 64);  // 32 KiB of noise
  for (const char* name : {"b.png", "b.exr"}) {
    const fs::path p = d / name;
    put(p, "keep\n");
    EXPECT_THROW(scenes::write_image(p.string(), img), std::runtime_error) << name;
    EXPECT_EQ(slurp(p), "keep\n") << name;
    EXPECT_TRUE(temp_files(d).empty());
  }
  // the command line: exit 1, one line, the old file kept
  const CliResult r = run_cli("--scene bump --width 320 --height 180 --out " + (d / "b.png").string());
  EXPECT_EQ(r.code, 1) << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  EXPECT_NE(r.err.find("No space left on device"), std::string::npos) << r.err;
  EXPECT_EQ(slurp(d / "b.png"), "keep\n");
  EXPECT_TRUE(temp_files(d).empty());
  ::umount2(d.c_str(), MNT_DETACH);
  fs::remove_all(d);
}

// The temp name is short and fixed: a target name of 251 bytes (the limit is 255)
// is written.
TEST(Output, LongestNamesAreWritten) {
  const fs::path d = fresh_dir("long");
  const std::string name = std::string(251, 'x') + ".png";
  ASSERT_EQ(name.size(), 255u);
  scenes::write_image((d / name).string(), noise_image(8, 8));
  EXPECT_TRUE(reads_completely(d / name, 8, 8));
  EXPECT_TRUE(temp_files(d).empty());
  fs::remove_all(d);
}

// Writing through a symbolic link replaces its target; the link stays a link. A
// dangling link creates its target.
TEST(Output, SymlinksAreFollowed) {
  const fs::path d = fresh_dir("link");
  fs::create_directories(d / "real");
  put(d / "real" / "t.png", "old");
  fs::create_symlink("real/t.png", d / "link.png");
  fs::create_symlink("link.png", d / "link2.png");  // a chain
  scenes::write_image((d / "link2.png").string(), noise_image(8, 4));
  EXPECT_TRUE(fs::is_symlink(d / "link.png"));
  EXPECT_TRUE(fs::is_symlink(d / "link2.png"));
  EXPECT_TRUE(reads_completely(d / "real" / "t.png", 8, 4));
  fs::create_symlink("real/new.exr", d / "dangling.exr");
  scenes::write_image((d / "dangling.exr").string(), noise_image(4, 4));
  EXPECT_TRUE(fs::is_symlink(d / "dangling.exr"));
  EXPECT_TRUE(reads_completely(d / "real" / "new.exr", 4, 4));
  EXPECT_TRUE(temp_files(d).empty());
  fs::remove_all(d);
}

// A replaced file keeps its mode; a new file gets 0666 & ~umask.
TEST(Output, ModesAreKept) {
  const fs::path d = fresh_dir("mode");
  const mode_t old_mask = ::umask(022);
  const auto mode = [](const fs::path& p) {
    struct stat st;
    return ::stat(p.c_str(), &st) == 0 ? st.st_mode & 07777 : mode_t(~0u);
  };
  put(d / "private.png", "x");
  ::chmod((d / "private.png").c_str(), 0600);
  put(d / "group.exr", "x");
  ::chmod((d / "group.exr").c_str(), 0640);
  scenes::write_image((d / "private.png").string(), noise_image(4, 4));
  scenes::write_image((d / "group.exr").string(), noise_image(4, 4));
  scenes::write_image((d / "new.png").string(), noise_image(4, 4));
  EXPECT_EQ(mode(d / "private.png"), 0600u);
  EXPECT_EQ(mode(d / "group.exr"), 0640u);
  EXPECT_EQ(mode(d / "new.png"), 0644u);
  ::umask(027);
  scenes::write_image((d / "new2.png").string(), noise_image(4, 4));
  EXPECT_EQ(mode(d / "new2.png"), 0640u);
  ::umask(old_mask);
  fs::remove_all(d);
}

// Encoding in memory gives the bytes OpenImageIO writes to a file itself (the
// images stay the same bytes).
TEST(Output, EncodedBytesEqualADirectFileWrite) {
  const fs::path d = fresh_dir("bytes");
  const scenes::FrameImage img = noise_image(33, 17);
  {
    const fs::path p = d / "direct.png";
    auto out = OIIO::ImageOutput::create(p.string());
    ASSERT_TRUE(out);
    OIIO::ImageSpec spec(33, 17, 4, OIIO::TypeDesc::UINT8);
    spec.attribute("oiio:ColorSpace", "sRGB");
    ASSERT_TRUE(out->open(p.string(), spec));
    ASSERT_TRUE(out->write_image(OIIO::TypeDesc::UINT8, img.rgba8.data()));
    ASSERT_TRUE(out->close());
    const auto bytes = scenes::encode_image(p.string(), img);
    EXPECT_EQ(std::string(bytes.begin(), bytes.end()), slurp(p));
  }
  {
    const fs::path p = d / "direct.exr";
    scenes::write_image(p.string(), img);  // via memory
    OIIO::ImageSpec spec(33, 17, 5, OIIO::TypeDesc::FLOAT);
    spec.channelnames = {"R", "G", "B", "A", "Z"};
    spec.z_channel = 4;
    spec.alpha_channel = 3;
    const float chroma[8] = {0.64f, 0.33f, 0.30f, 0.60f, 0.15f, 0.06f, 0.3127f, 0.3290f};
    spec.attribute("chromaticities", OIIO::TypeDesc(OIIO::TypeDesc::FLOAT, 8), chroma);
    spec.attribute("colorInteropID", "srgb_rec709_display");
    spec.attribute("DateTime", "");
    std::vector<float> px(size_t(33) * 17 * 5);
    for (size_t i = 0; i < size_t(33) * 17; ++i) {
      for (int c = 0; c < 4; ++c) px[5 * i + c] = img.rgba32f[4 * i + c];
      px[5 * i + 4] = float(scenes::view_distance(img.depth[i], img.depth_range));
    }
    const fs::path q = d / "file.exr";
    auto out = OIIO::ImageOutput::create(q.string());
    ASSERT_TRUE(out->open(q.string(), spec));
    ASSERT_TRUE(out->write_image(OIIO::TypeDesc::FLOAT, px.data()));
    ASSERT_TRUE(out->close());
    EXPECT_EQ(slurp(p), slurp(q));
  }
  fs::remove_all(d);
}

// SIGINT and SIGTERM during a sequence: exit 130 / 143, the frame in flight's temp
// file removed, every completed frame intact.
TEST(Output, InterruptedSequenceLeavesCompleteFramesOnly) {
  int run = 0;
  for (int sig : {SIGINT, SIGTERM}) {
    for (int delay_ms : {0, 7, 23}) {
      const fs::path d = fresh_dir("sig" + std::to_string(run++));
      const std::string out = (d / "f_######.png").string();
      const pid_t pid = ::fork();
      ASSERT_GE(pid, 0);
      if (pid == 0) {
        const int null = ::open("/dev/null", O_WRONLY);
        ::dup2(null, 1);
        ::dup2(null, 2);
        ::execl(RASTER_RENDER_EXE, RASTER_RENDER_EXE, "--scene", "toon", "--width", "96", "--height", "54", "--threads",
                "1", "--frames", "1000000", "--out", out.c_str(), static_cast<char*>(nullptr));
        ::_exit(127);
      }
      // a few frames written, then the signal at a varying point of the next write
      const auto t0 = std::chrono::steady_clock::now();
      while (!fs::exists(d / "f_000003.png") && std::chrono::steady_clock::now() - t0 < std::chrono::seconds(30))
        std::this_thread::sleep_for(std::chrono::milliseconds(1));
      std::this_thread::sleep_for(std::chrono::milliseconds(delay_ms));
      ::kill(pid, sig);
      int status = 0;
      ASSERT_EQ(::waitpid(pid, &status, 0), pid);
      ASSERT_TRUE(WIFEXITED(status)) << "killed by signal " << WTERMSIG(status);
      EXPECT_EQ(WEXITSTATUS(status), 128 + sig);
      EXPECT_TRUE(temp_files(d).empty()) << temp_files(d).front();
      int frames = 0;
      for (const auto& e : fs::directory_iterator(d)) {
        EXPECT_TRUE(reads_completely(e.path(), 96, 54)) << e.path();
        ++frames;
      }
      EXPECT_GE(frames, 4);
      fs::remove_all(d);
    }
  }
}

// Every bad option or input: a non-zero exit, exactly one line on stderr naming the
// problem, and nothing written: no output file, no temp file, no --dump-textures
// directory.
class BadInput : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = fresh_dir("bad");
    // a truncated PNG
    std::vector<uint32_t> px(64 * 64);
    for (size_t i = 0; i < px.size(); ++i) px[i] = uint32_t(i * 2654435761u);
    write8(dir_ / "full.png", 64, 64, px.data());
    const std::string bytes = slurp(dir_ / "full.png");
    put(dir_ / "cut.png", bytes.substr(0, bytes.size() / 2));
    // a float albedo with a NaN at x 2, y 1, channel 1
    std::vector<float> f(4 * 4 * 4, 0.5f);
    f[(1 * 4 + 2) * 4 + 1] = std::numeric_limits<float>::quiet_NaN();
    write_float(dir_ / "nan.exr", 4, 4, f.data());
    // sky directories: good faces; px twice; px an EXR with an infinity at x 3, y 0, channel 2
    fs::create_directories(dir_ / "sky_dup");
    fs::create_directories(dir_ / "sky_inf");
    for (const char* n : {"px", "nx", "py", "ny", "pz", "nz"}) {
      write8(dir_ / "sky_dup" / (std::string(n) + ".png"), 4, 4, px.data());
      if (std::string(n) != "px") write8(dir_ / "sky_inf" / (std::string(n) + ".png"), 4, 4, px.data());
    }
    write8(dir_ / "sky_dup" / "px.tif", 4, 4, px.data());
    std::vector<float> g(4 * 4 * 4, 0.25f);
    g[(0 * 4 + 3) * 4 + 2] = std::numeric_limits<float>::infinity();
    write_float(dir_ / "sky_inf" / "px.exr", 4, 4, g.data());
  }
  static void TearDownTestSuite() { fs::remove_all(dir_); }

  static void write8(const fs::path& p, int w, int h, const uint32_t* px) {
    auto out = OIIO::ImageOutput::create(p.string());
    ASSERT_TRUE(out && out->open(p.string(), OIIO::ImageSpec(w, h, 4, OIIO::TypeDesc::UINT8)) &&
                out->write_image(OIIO::TypeDesc::UINT8, px) && out->close());
  }
  static void write_float(const fs::path& p, int w, int h, const float* px) {
    auto out = OIIO::ImageOutput::create(p.string());
    ASSERT_TRUE(out && out->open(p.string(), OIIO::ImageSpec(w, h, 4, OIIO::TypeDesc::FLOAT)) &&
                out->write_image(OIIO::TypeDesc::FLOAT, px) && out->close());
  }

  /// Runs args as a render (a small image, an output file) or, with --compare, alone,
  /// and checks the contract; returns the message.
  static std::string expect_rejected(const std::string& args, const std::string& needle) {
    const fs::path out = fresh_out();
    if (args.find("--compare") != std::string::npos) return check(run_cli(args), args, needle, out);
    return check(run_cli("--width 32 --height 18 " + args + " --out " + (out / "x.png").string()), args, needle, out);
  }
  /// The same for args given to --dump-textures (every scene's textures: the
  /// parameters of any scene apply).
  static std::string expect_dump_rejected(const std::string& args, const std::string& needle) {
    const fs::path out = fresh_out();
    return check(run_cli(args + " --dump-textures " + (out / "tex").string()), args, needle, out);
  }
  static fs::path fresh_out() {
    const fs::path out = dir_ / "out";
    fs::remove_all(out);
    fs::create_directories(out);
    return out;
  }
  static std::string check(const CliResult& r, const std::string& args, const std::string& needle,
                           const fs::path& out) {
    EXPECT_NE(r.code, 0) << args;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << args << " -> " << r.err;
    EXPECT_NE(r.err.find(needle), std::string::npos) << args << " -> " << r.err;
    EXPECT_TRUE(fs::is_empty(out)) << args << ": something was written";
    return r.err;
  }
  static std::string path(const char* name) { return (dir_ / name).string(); }
  static fs::path dir_;
};
fs::path BadInput::dir_;

TEST_F(BadInput, SamplesPerPixel) {
  expect_rejected("--spp 0", "--spp must be a square (1, 4, 9, 16, ...) up to 4096, not 0");
  expect_rejected("--spp -4", "not -4");
  expect_rejected("--spp 5", "--spp must be a square");
  expect_rejected("--spp 8192", "not 8192");
}

TEST_F(BadInput, Threads) {
  for (const char* t : {"10000000", "2147483647", "1025", "-1"})
    expect_rejected(std::string("--threads ") + t, "--threads must be 0 (all cores) or 1..1024, not " + std::string(t));
}

TEST_F(BadInput, Sizes) {
  expect_rejected("--scene env --cube-size 16384", "env.cube_size (--cube-size) must be in 1..4096, not 16384");
  expect_dump_rejected("--cube-size 0", "env.cube_size (--cube-size) must be in 1..4096, not 0");
  const std::string m = expect_dump_rejected("--texture-size 0", "--texture-size must be in 16..4096, not 0");
  EXPECT_EQ(m.find("make_brick"), std::string::npos) << m;
  expect_rejected("--scene bump --texture-size 0", "--texture-size must be in 16..4096, not 0");
  expect_dump_rejected("--filter cubic", "--filter must be nearest, bilinear or trilinear");
}

TEST_F(BadInput, CorruptAndNonFiniteTextures) {
  const std::string m = expect_rejected("--scene bump --albedo " + path("cut.png"),
                                        "cannot read '" + path("cut.png") + "': truncated or corrupt image");
  EXPECT_EQ(m.find("libpng"), std::string::npos) << m;
  expect_dump_rejected("--normal-map " + path("cut.png"), "truncated or corrupt image");  // --dump-textures loads it
  expect_rejected("--scene bump --albedo " + path("missing.png"), "does not exist");
  expect_rejected("--scene bump --albedo " + path("nan.exr"), "NaN texel at x 2, y 1, channel 1");
  expect_rejected("--scene env --sky " + path("sky_inf"), "infinite texel at x 3, y 0, channel 2");
  expect_rejected("--compare " + path("cut.png") + " " + path("full.png"), "cannot read image '" + path("cut.png"));
}

TEST_F(BadInput, SkyDirectories) {
  expect_rejected("--scene env --sky " + path("nosuch"),
                  "env.sky (--sky) '" + path("nosuch") + "': directory does not exist");
  expect_rejected("--scene env --sky " + path("full.png"), "not a directory");
  expect_rejected("--scene env --sky " + path("sky_dup"),
                  "two files for face px, '" + path("sky_dup/px.png") + "' and '" + path("sky_dup/px.tif") + "'");
  expect_dump_rejected("--sky " + path("nosuch"), "does not exist");  // every scene's textures: still checked
}

// --compare's own options: --flip-ppd finite and > 0, --flip-mode one of three,
// --diff-out a writable .png; each is an error without --compare.
TEST_F(BadInput, CompareOptions) {
  const std::string cmp = "--compare " + path("full.png") + " " + path("full.png");
  expect_rejected(cmp + " --flip-ppd 0", "--flip-ppd must be a finite number > 0, not 0");
  expect_rejected(cmp + " --flip-ppd -3", "not -3");
  expect_rejected(cmp + " --flip-ppd inf", "--flip-ppd must be a finite number > 0, not inf");
  expect_rejected(cmp + " --flip-mode log", "--flip-mode must be auto, ldr or hdr, not 'log'");
  expect_rejected(cmp + " --diff-out " + (dir_ / "out" / "map.jpg").string(), "--diff-out must name a .png file");
  expect_rejected(cmp + " --diff-out " + (dir_ / "out" / "nosuch" / "map.png").string(), "nosuch");
  expect_rejected("--flip-ppd 30", "--flip-ppd applies to --compare only");
  expect_rejected("--diff-out m.png", "--diff-out applies to --compare only");
  expect_rejected("--flip-mode hdr", "--flip-mode applies to --compare only");
}

// --compare --diff-out writes FLIP's error map as a PNG of the images' size (magma:
// the identical pair is magma(0) everywhere, a changed frame has brighter pixels);
// --flip-ppd reaches the JSON; two EXRs are compared with HDR-FLIP.
TEST(Cli, CompareWritesTheErrorMap) {
  const fs::path d = fresh_dir("diffmap");
  for (const char* t : {"1", "1.5"})
    for (const char* ext : {"png", "exr"}) {
      const CliResult r = run_cli(std::string("--width 48 --height 27 --time ") + t + " --out " +
                                  (d / (std::string("t") + t + "." + ext)).string());
      ASSERT_EQ(r.code, 0) << r.err;
    }
  const auto read_map = [](const fs::path& p) {
    OIIO::ImageBuf buf(p.string());
    EXPECT_TRUE(buf.read(0, 0, true, OIIO::TypeDesc::UINT8)) << p;
    EXPECT_EQ(buf.spec().width, 48);
    EXPECT_EQ(buf.spec().height, 27);
    std::vector<unsigned char> px(size_t(48) * 27 * buf.nchannels());
    buf.get_pixels(buf.roi(), OIIO::TypeDesc::UINT8, px.data());
    return std::make_pair(px, buf.nchannels());
  };
  const CliResult same = run_cli("--compare " + (d / "t1.png").string() + " " + (d / "t1.png").string() +
                                 " --diff-out " + (d / "same.png").string());
  ASSERT_EQ(same.code, 0) << same.err;
  EXPECT_NE(same.out.find("\"flip_mode\":\"ldr\""), std::string::npos) << same.out;
  const auto [zero, nch] = read_map(d / "same.png");
  ASSERT_GE(nch, 3);
  for (size_t i = 0; i < zero.size(); i += nch) ASSERT_LE(zero[i] + zero[i + 1] + zero[i + 2], 6) << i;
  const CliResult moved = run_cli("--compare " + (d / "t1.png").string() + " " + (d / "t1.5.png").string() +
                                  " --diff-out " + (d / "moved.png").string() + " --flip-ppd 30");
  ASSERT_EQ(moved.code, 0) << moved.err;
  EXPECT_NE(moved.out.find("\"flip_ppd\":30}"), std::string::npos) << moved.out;
  const auto [px, n2] = read_map(d / "moved.png");
  int bright = 0;
  for (size_t i = 0; i < px.size(); i += n2) bright += px[i] > 128;
  EXPECT_GT(bright, 10);
  const CliResult hdr = run_cli("--compare " + (d / "t1.exr").string() + " " + (d / "t1.5.exr").string());
  ASSERT_EQ(hdr.code, 0) << hdr.err;
  EXPECT_NE(hdr.out.find("\"flip_mode\":\"hdr\",\"flip_ppd\":67.02"), std::string::npos) << hdr.out;
  EXPECT_NE(hdr.out.find("\"flip_exposures\":{"), std::string::npos) << hdr.out;
  fs::remove_all(d);
}

// --stats reports the threads used; --compare tells identical images ("inf") apart.
TEST(Cli, StatsThreadsAndComparePsnr) {
  const fs::path d = fresh_dir("cli");
  const CliResult r = run_cli("--width 32 --height 18 --threads 3 --stats --out " + (d / "a.png").string());
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("\"threads\":3,"), std::string::npos) << r.out;
  const CliResult c = run_cli("--compare " + (d / "a.png").string() + " " + (d / "a.png").string());
  ASSERT_EQ(c.code, 0) << c.err;
  EXPECT_NE(c.out.find("\"psnr\":\"inf\""), std::string::npos) << c.out;
  fs::remove_all(d);
}

// Bounds of the checks themselves.
TEST(Validate, Bounds) {
  EXPECT_NO_THROW(scenes::check_threads(0));
  EXPECT_NO_THROW(scenes::check_threads(scenes::kMaxThreads));
  EXPECT_THROW(scenes::check_threads(scenes::kMaxThreads + 1), std::runtime_error);
  EXPECT_NO_THROW(scenes::check_spp(1));
  EXPECT_NO_THROW(scenes::check_spp(4096));
  EXPECT_THROW(scenes::check_spp(0), std::runtime_error);
  scenes::EnvOptions o;
  EXPECT_NO_THROW(o.validate());
  o.cube_size = scenes::kMaxCubeSize;
  EXPECT_NO_THROW(o.validate());
  o.cube_size = scenes::kMaxCubeSize + 1;
  EXPECT_THROW(o.validate(), std::runtime_error);
  scenes::BumpOptions b;
  EXPECT_NO_THROW(b.validate());
  b.texture_size = scenes::kMinTextureSize - 1;
  EXPECT_THROW(b.validate(), std::runtime_error);
  b.texture_size = scenes::kMinTextureSize;
  b.filter = "cubic";
  EXPECT_THROW(b.validate(), std::runtime_error);
  b.filter = "nearest";
  b.albedo = "/nonexistent/albedo.png";
  EXPECT_THROW(b.validate(), std::runtime_error);
}
