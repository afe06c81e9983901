// tasc-taskc: compiles a task file into C++ (run by the build through tasc_add_task()).
//
//   tasc-taskc TASK.yaml --out-dir DIR [--name NAME] [--depfile FILE]
//   tasc-taskc TASK.yaml --check            validate only, print a summary
#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>
#include <string>

#include "codegen.hpp"
#include "task_spec.hpp"

namespace {

/// Writes only when the content changed, so an unchanged task does not rebuild.
void write_if_changed(const std::filesystem::path& path, const std::string& content) {
  std::ifstream in(path);
  if (in) {
    std::stringstream old;
    old << in.rdbuf();
    if (old.str() == content) return;
  }
  std::ofstream out(path);
  out << content;
  if (!out) throw std::runtime_error("cannot write " + path.string());
}

int usage() {
  std::cerr << "usage: tasc-taskc TASK.yaml (--out-dir DIR [--name NAME] [--depfile FILE] | --check)\n";
  return 2;
}

}  // namespace

int main(int argc, char** argv) {
  std::string input, out_dir, name, depfile;
  bool check = false;
  for (int i = 1; i < argc; ++i) {
    std::string a = argv[i];
    auto value = [&]() -> std::string {
      if (i + 1 >= argc) throw std::runtime_error(a + " needs a value");
      return argv[++i];
    };
    try {
      if (a == "--out-dir")
        out_dir = value();
      else if (a == "--name")
        name = value();
      else if (a == "--depfile")
        depfile = value();
      else if (a == "--check")
        check = true;
      else if (!a.empty() && a[0] == '-')
        return usage();
      else
        input = a;
    } catch (const std::exception& e) {
      std::cerr << "tasc-taskc: " << e.what() << "\n";
      return 2;
    }
  }
  if (input.empty() || (out_dir.empty() && !check)) return usage();
  try {
    tasc::taskc::TaskSpec spec = tasc::taskc::load_task(input);
    if (!name.empty() && name != spec.name) {
      std::cerr << input << ": error: the build names this task '" << name << "' but the file says task: '"
                << spec.name << "'\n";
      return 1;
    }
    if (check) {
      std::cout << spec.name << ": " << spec.size(tasc::taskc::VarKind::Robot) << " robot, "
                << spec.size(tasc::taskc::VarKind::Feature) << " feature, "
                << spec.size(tasc::taskc::VarKind::Uncertainty) << " uncertainty coordinates, "
                << spec.loops.size() << " loops, " << spec.outputs.size() << " outputs, "
                << spec.measurements.size() << " measurements, " << spec.tunable_count
                << " tunable parameters\n";
      return 0;
    }
    tasc::taskc::GeneratedCode code = tasc::taskc::generate(spec);
    std::filesystem::create_directories(out_dir);
    std::filesystem::path dir(out_dir);
    for (const auto& [file, text] : code.files) write_if_changed(dir / file, text);
    if (!depfile.empty()) {
      std::ostringstream d;
      d << (dir / (spec.name + ".cpp")).string() << ":";
      for (const auto& f : spec.dependencies) d << " " << std::filesystem::absolute(f).string();
      d << "\n";
      write_if_changed(depfile, d.str());
    }
    return 0;
  } catch (const tasc::taskc::TaskError& e) {
    std::cerr << e.what() << "\n";
    return 1;
  } catch (const std::exception& e) {
    std::cerr << input << ": error: " << e.what() << "\n";
    return 1;
  }
}
