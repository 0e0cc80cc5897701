// Loading and unloading plugin libraries leaks nothing: the library goes once its last object is
// gone, and in the sanitizer build LeakSanitizer checks, right after the unload, that nothing the
// load, the objects or the unload allocated is left unreachable.
#include <imrl/runtime/loader.hpp>

#include <gtest/gtest.h>

#include <dlfcn.h>

#if defined(__SANITIZE_ADDRESS__)
#define IMRL_LEAK_CHECKED 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
#define IMRL_LEAK_CHECKED 1
#endif
#endif
#if defined(IMRL_LEAK_CHECKED)
#include <sanitizer/lsan_interface.h>
#endif

namespace {

bool library_is_loaded(const char* path) {
  void* handle = ::dlopen(path, RTLD_NOW | RTLD_NOLOAD);
  if (handle == nullptr) return false;
  ::dlclose(handle);
  return true;
}

TEST(PluginLifetime, LoadingUsingAndUnloadingLeaksNothing) {
  for (int round = 0; round < 3; ++round) {
    {
      const auto plugin = imrl::runtime::loaded_plugin::load(FAULTY_WORLD_PLUGIN);
      const nlohmann::json params = {{"mode", "none"}, {"at", 0}, {"delay_us", 0}, {"size", 6}};
      std::shared_ptr<imrl::environment> world = plugin->make_environment(params);
      static_cast<void>(world->reset(1));
      for (int i = 0; i < 100; ++i) static_cast<void>(world->step(i % 2));
      EXPECT_TRUE(library_is_loaded(FAULTY_WORLD_PLUGIN));
      // A refused request (an environment plugin asked for a learner) leaves nothing behind.
      EXPECT_THROW(static_cast<void>(plugin->make_learner(params, {world->spec(), 1})), imrl::runtime::user_error);
    }
    EXPECT_FALSE(library_is_loaded(FAULTY_WORLD_PLUGIN)) << "round " << round << ": the library stayed loaded";
    // A library that fails to load leaves nothing behind either.
    EXPECT_THROW(static_cast<void>(imrl::runtime::loaded_plugin::load(NEEDS_DEPENDENCY_PLUGIN)),
                 imrl::runtime::load_error);
  }
#if defined(IMRL_LEAK_CHECKED)
  EXPECT_EQ(__lsan_do_recoverable_leak_check(), 0) << "LeakSanitizer found leaks (reported above)";
#endif
}

} // namespace
