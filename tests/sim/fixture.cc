#include "tests/sim/fixture.h"

#include "sim/tasks/libero10/registry.h"
#include "sim/world.h"

namespace fdb::sim::testing {

void MujocoTest::SetUp() {
  InstallWarningCounter();
  warnings_at_start_ = WarningCount();
}

void MujocoTest::TearDown() {
  EXPECT_EQ(WarningCount(), warnings_at_start_) << "MuJoCo warned: " << LastWarning();
}

const Task& Libero0() {
  static std::unique_ptr<Task> task = libero10::MakePutSoupAndSauceInBasket();
  return *task;
}

const Scene& Libero0Scene() {
  static Scene scene(Libero0());
  return scene;
}

}  // namespace fdb::sim::testing
