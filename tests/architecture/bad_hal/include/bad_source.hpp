// A hal header that breaks the rule, for the checker's own test (it must fail on it).
#pragma once
#include <tasc/hal/hardware.hpp>
#include <tasc/task_kernel.hpp>
