// Test fixture for physics tests: fails a test on any MuJoCo warning or error (as MuJoCo's
// own test/fixture.h does), and offers the LIBERO-10 task 0 scene.
#pragma once

#include <gtest/gtest.h>

#include <memory>

#include "sim/env.h"
#include "sim/scene.h"
#include "sim/task.h"

namespace fdb::sim::testing {

class MujocoTest : public ::testing::Test {
 protected:
  void SetUp() override;
  void TearDown() override;  // fails the test if MuJoCo warned during it

 private:
  int warnings_at_start_ = 0;
};

// The first LIBERO-10 task and its scene, loaded once per test binary.
const Task& Libero0();
const Scene& Libero0Scene();

}  // namespace fdb::sim::testing
