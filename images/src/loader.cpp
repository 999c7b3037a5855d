// Loads haze_oiio.so (plugin.hpp).
#include <dlfcn.h>

#include <filesystem>
#include <future>
#include <mutex>
#include <stdexcept>
#include <string>

#include "haze/images/plugin.hpp"

namespace haze::images {
namespace {

constexpr const char* module_name = "haze_oiio.so";

const Module* load() {
  std::string tried;
  std::error_code ec;
  const std::filesystem::path exe = std::filesystem::read_symlink("/proc/self/exe", ec);
  std::vector<std::filesystem::path> places;
  if (!ec) places.push_back(exe.parent_path() / module_name);
  places.push_back(std::filesystem::path(HAZE_MODULE_DIR) / module_name);
  for (const auto& p : places) {
    if (void* handle = dlopen(p.c_str(), RTLD_NOW | RTLD_LOCAL)) {
      using Entry = const Module* (*)();
      if (auto entry = reinterpret_cast<Entry>(dlsym(handle, "haze_oiio_module"))) return entry();
      tried += "\n  " + p.string() + ": no haze_oiio_module symbol";
      continue;
    }
    const char* e = dlerror();
    tried += "\n  " + p.string() + ": " + (e ? e : "cannot load");
  }
  throw std::runtime_error("cannot load haze's image module (OpenImageIO); tried:" + tried);
}

// The module is loaded once: by the background thread of preload_images() if that was
// called first, else by the first images() call itself (no thread).
struct Loader {
  std::mutex mutex;
  bool started = false;
  std::shared_future<const Module*> module;
  void start(bool background) {
    std::lock_guard lock(mutex);
    if (started) return;
    started = true;
    if (background) {
      module = std::async(std::launch::async, load).share();
    } else {
      std::promise<const Module*> done;
      try {
        done.set_value(load());
      } catch (...) {
        done.set_exception(std::current_exception());
      }
      module = done.get_future().share();
    }
  }
};

Loader& loader() {
  static Loader l;
  return l;
}

}  // namespace

void preload_images() { loader().start(true); }

const Module& images() {
  Loader& l = loader();
  l.start(false);
  return *l.module.get();  // rethrows the loader's error
}

}  // namespace haze::images
