// Runs the consumer's own compiled task (press.yaml) in tasc's simulated closed loop.
#include <press/press.hpp>
#include <tasc/loop/closed_loop.hpp>

#include <cstdio>

int main() {
  tasc::loop::RunSettings s;
  s.task = "press";
  s.seconds = 10;
  s.rate = 500;
  s.estimate = {"none"};
  const tasc::loop::RunResult r = tasc::loop::ClosedLoop<tasc::tasks::press::Task>(s).run();
  std::printf("%s", tasc::loop::summary_text(r).c_str());
  std::printf("press: chi_q %d, chi_f %d, chi_u %d, outputs %d\n", tasc::tasks::press::Task::nq,
              tasc::tasks::press::Task::nf, tasc::tasks::press::Task::nu, tasc::tasks::press::Task::ny);
  return r.converged ? 0 : 1;
}
