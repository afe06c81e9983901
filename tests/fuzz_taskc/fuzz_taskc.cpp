// libFuzzer target over the task compiler: the input is a task file (next to copies of the
// shipped templates, so `include: [puma560.yaml]` works), loaded and, when it loads,
// turned into C++. The only acceptable failure is a TaskError: a crash, a hang, memory
// exhaustion or any other exception is a finding (issue 11: "the task compiler survives
// any file").
#include <codegen.hpp>
#include <task_spec.hpp>

#include <unistd.h>
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <string>

namespace {

std::string scratch_dir() {
  namespace fs = std::filesystem;
  const fs::path dir = fs::temp_directory_path() / ("tasc_fuzz_taskc_" + std::to_string(getpid()));
  fs::create_directories(dir);
  for (const auto& t : fs::directory_iterator(TASC_TEMPLATES))
    fs::copy_file(t.path(), dir / t.path().filename(), fs::copy_options::overwrite_existing);
  return dir.string();
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const std::string dir = scratch_dir();
  const std::string path = dir + "/input.yaml";
  {
    std::ofstream out(path, std::ios::binary | std::ios::trunc);
    out.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
  }
  try {
    const tasc::taskc::TaskSpec spec = tasc::taskc::load_task(path);
    (void)tasc::taskc::generate(spec);
  } catch (const tasc::taskc::TaskError&) {
  }
  return 0;
}
