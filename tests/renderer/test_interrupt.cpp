// `haze render` as a process that is killed or interrupted (issue 9, item 4):
//  - SIGKILL at several moments, before and in the middle of writing the images, never leaves
//    a truncated target: each is the old image byte for byte or the complete new one;
//  - SIGTERM or SIGINT stops the render, writes OUT.partial.exr and exits with 128 + signal;
//    `--resume OUT.partial.exr` then gives exactly the uninterrupted image.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <thread>

#include "haze/renderer/image_io.hpp"
#include "haze/renderer/partial.hpp"

extern char** environ;

namespace {

using namespace haze::renderer;
namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

// A fresh directory of this process (other test runs may use the same names at the same time).
fs::path fresh_dir(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / (name + "_" + std::to_string(::getpid()));
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

std::string read_bytes(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

// Starts `haze ARGS...` with stdout and stderr sent to `log`.
pid_t spawn_haze(const std::vector<std::string>& args, const fs::path& log) {
  std::vector<std::string> all{HAZE_BINARY};
  all.insert(all.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (auto& a : all) argv.push_back(a.data());
  argv.push_back(nullptr);
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, STDOUT_FILENO, log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_adddup2(&actions, STDOUT_FILENO, STDERR_FILENO);
  pid_t pid = -1;
  const int rc = posix_spawn(&pid, argv[0], &actions, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  return rc == 0 ? pid : -1;
}

int wait_status(pid_t pid) {
  int status = 0;
  while (waitpid(pid, &status, 0) < 0 && errno == EINTR) {
  }
  return status;
}

// True once process `pid` catches signal `sig` (its handler is installed), from the SigCgt
// mask of /proc/PID/status; false if the process is gone.
bool catches(pid_t pid, int sig) {
  std::ifstream in("/proc/" + std::to_string(pid) + "/status");
  std::string line;
  while (std::getline(in, line))
    if (line.rfind("SigCgt:", 0) == 0) return (std::stoull(line.substr(7), nullptr, 16) >> (sig - 1)) & 1;
  return false;
}

bool alive(pid_t pid) {
  int status = 0;
  return waitpid(pid, &status, WNOHANG) == 0;
}

// The temporary file write_image is writing for `target` in `dir` (".stem.haze-tmp-PID.ext").
fs::path temp_of(const fs::path& target, pid_t pid) {
  return target.parent_path() / ("." + target.stem().string() + ".haze-tmp-" + std::to_string(pid) +
                                 target.extension().string());
}

std::uintmax_t size_or_zero(const fs::path& p) {
  std::error_code ec;
  const auto s = fs::file_size(p, ec);
  return ec ? 0 : s;
}

const char* small_scene = R"([camera]
resolution = [24, 16]
[[light]]
position = [0, 2, 0]
intensity = 10
)";

// Kills `haze render` with SIGKILL at six moments; after each, both targets are either the
// old images byte for byte or the complete new ones, never anything else.
TEST(Interrupt, SigkillNeverLeavesATruncatedImage) {
  const fs::path d = fresh_dir("haze_test_sigkill");
  const std::string scene = std::string(HAZE_TEST_DATA_DIR) + "/renderer/data/large_image.toml";
  const fs::path exr = d / "img.exr", png = d / "img.png", log = d / "log.txt";
  const std::vector<std::string> args{"render", scene, "-o", exr.string(), "-o", png.string(),
                                      "--shadows", "none", "-q"};
  // The complete new images, from an uninterrupted run.
  pid_t pid = spawn_haze(args, log);
  ASSERT_GT(pid, 0);
  int status = wait_status(pid);
  ASSERT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << read_bytes(log);
  const Image new_exr = read_image(exr), new_png = read_image(png);
  const std::uintmax_t exr_size = fs::file_size(exr);
  // The old images: a different, small render.
  std::ofstream(d / "old.toml") << small_scene;
  pid = spawn_haze({"render", (d / "old.toml").string(), "-o", exr.string(), "-o", png.string(), "-q"}, log);
  ASSERT_TRUE(WIFEXITED(wait_status(pid)));
  const std::string old_exr = read_bytes(exr), old_png = read_bytes(png);
  ASSERT_GT(old_exr.size(), 0u);

  // Moments: while rendering; as the EXR's temporary file appears; when it holds 30 % and
  // 70 % of the final size; while the PNG is written (the EXR already renamed).
  enum Moment { rendering, exr_opened, exr_30, exr_70, png_opened };
  int mid_write = 0;
  for (Moment m : {rendering, exr_opened, exr_30, exr_70, png_opened}) {
    SCOPED_TRACE("moment " + std::to_string(m));
    pid = spawn_haze(args, log);
    ASSERT_GT(pid, 0);
    const fs::path tmp_exr = temp_of(exr, pid), tmp_png = temp_of(png, pid);
    const auto deadline = Clock::now() + std::chrono::seconds(120);
    const auto reached = [&] {
      switch (m) {
        case rendering: return catches(pid, SIGTERM);
        case exr_opened: return fs::exists(tmp_exr);
        case exr_30: return size_or_zero(tmp_exr) >= exr_size * 3 / 10;
        case exr_70: return size_or_zero(tmp_exr) >= exr_size * 7 / 10;
        case png_opened: return fs::exists(tmp_png);
      }
      return false;
    };
    while (alive(pid) && !reached() && Clock::now() < deadline)
      std::this_thread::sleep_for(std::chrono::microseconds(200));
    kill(pid, SIGKILL);
    wait_status(pid);
    const bool left_temp = fs::exists(tmp_exr) || fs::exists(tmp_png);
    mid_write += left_temp;
    // Each target is the old file or the complete new image.
    const std::string now_exr = read_bytes(exr), now_png = read_bytes(png);
    if (now_exr != old_exr) {
      const Image img = read_image(exr);
      EXPECT_EQ(img.channels, new_exr.channels);
      EXPECT_EQ(img.pixels, new_exr.pixels);
    }
    if (now_png != old_png) {
      EXPECT_EQ(read_image(png).pixels, new_png.pixels);
    }
    // Before the EXR is renamed both are old; once the PNG is being written the EXR is new.
    if (m == rendering || (m != png_opened && fs::exists(tmp_exr))) {
      EXPECT_EQ(now_exr, old_exr);
      EXPECT_EQ(now_png, old_png);
    }
    if (m == png_opened && fs::exists(tmp_png)) {
      EXPECT_NE(now_exr, old_exr);
    }
    // A SIGKILL cannot be cleaned up after: the temporary file stays beside the target.
    fs::remove(tmp_exr);
    fs::remove(tmp_png);
  }
  // The test exercised what it claims: at least one kill landed in the middle of a write.
  EXPECT_GE(mid_write, 1);
  std::printf("SIGKILL: %d of 5 kills landed in the middle of a write\n", mid_write);
  fs::remove_all(d);
}

// SIGTERM (closed-form, a crop) and SIGINT (mc with a seed): exit status 128 + signal, no
// final image, OUT.partial.exr with the finished tiles; --resume gives the uninterrupted image
// bit for bit and removes the partial file.
TEST(Interrupt, SignalWritesPartialAndResumeCompletesIt) {
#if defined(__SANITIZE_ADDRESS__)
  // Under GCC 12's LeakSanitizer this test process crashes after the test has passed, in the
  // leak checker's own scan of dynamic TLS at exit ("Tracer caught signal 11", a DTV entry
  // left stale by glibc's _dl_resize_dtv once the image plugin's libraries are loaded beside
  // the glTF library's): a sanitizer fault, not a leak. The Release suite runs it.
  GTEST_SKIP() << "LeakSanitizer's exit-time DTLS scan crashes in this process (GCC 12)";
#endif
  const std::string scene = std::string(HAZE_TEST_DATA_DIR) + "/../scenes/default.toml";
  struct Case {
    int sig;
    std::vector<std::string> options;
  };
  for (const Case& k : {Case{SIGTERM, {"--crop", "0,480,0,112"}},
                        Case{SIGINT, {"--crop", "40,440,30,110", "--method", "mc", "--spp", "4",
                                      "--seed", "5"}}}) {
    SCOPED_TRACE(strsignal(k.sig));
    const fs::path d = fresh_dir("haze_test_signal");
    const fs::path out = d / "out.exr", ref = d / "ref.exr", log = d / "log.txt";
    std::vector<std::string> args{"render", scene, "-o", out.string(), "-q", "--threads", "1"};
    args.insert(args.end(), k.options.begin(), k.options.end());

    const pid_t pid = spawn_haze(args, log);
    ASSERT_GT(pid, 0);
    while (alive(pid) && !catches(pid, k.sig)) std::this_thread::sleep_for(std::chrono::milliseconds(1));
    // ~1 s of work on one idle core: the signal arrives after about a tenth of it.
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
    const auto sent = Clock::now();
    ASSERT_EQ(kill(pid, k.sig), 0);
    const int status = wait_status(pid);
    const double latency = std::chrono::duration<double>(Clock::now() - sent).count();
    ASSERT_TRUE(WIFEXITED(status)) << read_bytes(log);
    ASSERT_NE(WEXITSTATUS(status), 0) << "the render finished before the signal";
    ASSERT_EQ(WEXITSTATUS(status), 128 + k.sig) << read_bytes(log);
    EXPECT_FALSE(fs::exists(out));
    const fs::path partial = d / "out.partial.exr";
    ASSERT_TRUE(fs::exists(partial)) << read_bytes(log);
    const PartialFrame p = read_partial(partial);
    const auto done = std::count(p.frame.tile_done.begin(), p.frame.tile_done.end(), 1);
    EXPECT_LT(done, static_cast<long>(p.frame.tile_done.size()));
    EXPECT_NE(read_bytes(log).find("continue with the same command and --resume " + partial.string()),
              std::string::npos)
        << read_bytes(log);
    std::printf("%s: stopped %.3f s after the signal with %ld of %zu tiles finished\n",
                strsignal(k.sig), latency, static_cast<long>(done), p.frame.tile_done.size());

    // Resume, and an uninterrupted render of the same window on two threads.
    std::vector<std::string> resume = args;
    resume.insert(resume.end(), {"--resume", partial.string()});
    int s = wait_status(spawn_haze(resume, log));
    ASSERT_TRUE(WIFEXITED(s) && WEXITSTATUS(s) == 0) << read_bytes(log);
    std::vector<std::string> whole = args;
    whole[3] = ref.string();
    whole[6] = "2";
    s = wait_status(spawn_haze(whole, log));
    ASSERT_TRUE(WIFEXITED(s) && WEXITSTATUS(s) == 0) << read_bytes(log);
    const Image a = read_image(out), b = read_image(ref);
    EXPECT_EQ(a.channels, b.channels);
    ASSERT_EQ(a.pixels.size(), b.pixels.size());
    EXPECT_EQ(std::memcmp(a.pixels.data(), b.pixels.data(), a.pixels.size() * sizeof(float)), 0);
    EXPECT_FALSE(fs::exists(partial));
    // The partial file's finished tiles were already final.
    const int t = 16, tiles_x = (p.frame.window.width() + t - 1) / t;
    const std::size_t nc = p.frame.channels.size();
    for (int y = 0; y < p.frame.window.height(); ++y)
      for (int x = 0; x < p.frame.window.width(); ++x)
        if (p.frame.tile_done[(y / t) * tiles_x + x / t]) {
          for (std::size_t c = 0; c < nc; ++c)
            ASSERT_EQ(p.frame.at(x, y, static_cast<int>(c)), b.at(x, y, b.channel(p.frame.channels[c])));
        }
    fs::remove_all(d);
  }
}

// A resume with other options is refused before rendering, naming both.
TEST(Interrupt, ResumeWithOtherOptionsIsRefused) {
#if defined(__SANITIZE_ADDRESS__)
  // Under GCC 12's LeakSanitizer this test process crashes after the test has passed, in the
  // leak checker's own scan of dynamic TLS at exit ("Tracer caught signal 11", a DTV entry
  // left stale by glibc's _dl_resize_dtv once the image plugin's libraries are loaded beside
  // the glTF library's): a sanitizer fault, not a leak. The Release suite runs it.
  GTEST_SKIP() << "LeakSanitizer's exit-time DTLS scan crashes in this process (GCC 12)";
#endif
  const fs::path d = fresh_dir("haze_test_resume_refused");
  std::ofstream(d / "s.toml") << small_scene;
  const fs::path out = d / "o.exr", partial = d / "o.partial.exr", log = d / "log.txt";
  const std::string shadow{haze::shadows::default_shadow_method};
  const std::string key = render_key(d / "s.toml", "closed-form", shadow, 1, 0);
  Frame f;
  f.full_width = 24;
  f.full_height = 16;
  f.window = {0, 24, 0, 16};
  f.channels = {"R"};
  f.pixels.assign(24 * 16, 0.0f);
  f.tile_done = {1, 0};
  write_partial(partial, f, RenderMetadata{}, key);
  const int s = wait_status(spawn_haze({"render", (d / "s.toml").string(), "-o", out.string(), "--spp", "2",
                                        "--resume", partial.string()},
                                       log));
  ASSERT_TRUE(WIFEXITED(s));
  EXPECT_EQ(WEXITSTATUS(s), 1);
  EXPECT_EQ(read_bytes(log), "haze render: error: cannot resume from " + partial.string() +
                                 ": it was rendered with '" + key + "', this render is '" +
                                 render_key(d / "s.toml", "closed-form", shadow, 2, 0) +
                                 "' (give the same scene file, --method, --shadows, --spp and --seed)\n");
  EXPECT_FALSE(fs::exists(out));
  fs::remove_all(d);
}

// A resume after a file the scene reads has changed (here its mesh) is refused, naming the file:
// the finished tiles show the old mesh, the rest would show the new one.
TEST(Interrupt, ResumeAfterAMeshChangedIsRefused) {
  const fs::path d = fresh_dir("haze_test_resume_mesh");
  std::ofstream(d / "s.toml") << small_scene << "[[object]]\nshape = \"mesh\"\nfile = \"tri.obj\"\n";
  std::ofstream(d / "tri.obj") << "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n";
  const fs::path out = d / "o.exr", partial = d / "o.partial.exr", log = d / "log.txt";
  const std::string shadow{haze::shadows::default_shadow_method};
  const Scene scene = load_scene(d / "s.toml");
  ASSERT_EQ(scene.inputs.size(), 1u);
  EXPECT_EQ(scene.inputs[0].name, "tri.obj");
  const std::string key = render_key(d / "s.toml", "closed-form", shadow, 1, 0, scene.inputs);
  Frame f;
  f.full_width = scene.camera.width;
  f.full_height = scene.camera.height;
  f.window = {0, f.full_width, 0, f.full_height};
  f.channels = {"R"};
  f.pixels.assign(static_cast<std::size_t>(f.full_width) * f.full_height, 0.0f);
  const int tiles = ((f.full_width + 15) / 16) * ((f.full_height + 15) / 16);
  f.tile_done.assign(tiles, 0);
  f.tile_done[0] = 1;
  write_partial(partial, f, RenderMetadata{}, key);
  // The same mesh: the key matches (the resume itself is tested above).
  EXPECT_EQ(render_key(d / "s.toml", "closed-form", shadow, 1, 0, load_scene(d / "s.toml").inputs), key);
  std::ofstream(d / "tri.obj") << "v 0 0 0\nv 2 0 0\nv 0 1 0\nf 1 2 3\n";
  const int s = wait_status(spawn_haze({"render", (d / "s.toml").string(), "-o", out.string(), "--resume",
                                        partial.string()},
                                       log));
  ASSERT_TRUE(WIFEXITED(s));
  EXPECT_EQ(WEXITSTATUS(s), 1);
  EXPECT_EQ(read_bytes(log), "haze render: error: cannot resume from " + partial.string() +
                                 ": tri.obj changed since the interrupted render (a file the scene reads); the "
                                 "result would mix two scenes (render again without --resume, or restore the file)\n");
  EXPECT_FALSE(fs::exists(out));
  EXPECT_TRUE(fs::exists(partial));
  fs::remove_all(d);
}

}  // namespace
