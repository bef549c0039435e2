#include "bench/export_hdf5.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <hdf5.h>
#include <unistd.h>

#include <Eigen/Geometry>
#include <cstdlib>
#include <filesystem>

#include "bench/demos.h"
#include "core/dataset.h"
#include "core/error.h"
#include "core/files.h"

namespace fdb::bench {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

// two 32-pixel demonstrations of VLABench task 0 (images and proprioception), made once per
// process and removed at its exit
struct DemoFolder {
  std::string dir = (fs::temp_directory_path() / ("fdb_h5_demos_" + std::to_string(::getpid()))).string();
  DemoFolder() {
    fs::remove_all(dir);
    DemosConfig c;
    c.suite = "vlabench";
    c.tasks = {0};
    c.per_task = 2;
    c.image_size = 32;
    c.out = dir;
    c.quiet = true;
    Demos(c);
  }
  ~DemoFolder() { fs::remove_all(dir); }
};
const std::string& DemoDir() {
  static const DemoFolder folder;
  return folder.dir;
}

// a whole dataset as `T` (read through the HDF5 type `type`), its shape into dims
template <typename T>
std::vector<T> ReadArray(hid_t file, const std::string& path, hid_t type, std::vector<hsize_t>* dims) {
  const hid_t set = H5Dopen2(file, path.c_str(), H5P_DEFAULT);
  EXPECT_GE(set, 0) << path;
  const hid_t space = H5Dget_space(set);
  dims->assign(size_t(H5Sget_simple_extent_ndims(space)), 0);
  H5Sget_simple_extent_dims(space, dims->data(), nullptr);
  hsize_t n = 1;
  for (hsize_t d : *dims) n *= d;
  std::vector<T> v(n);
  H5Dread(set, type, H5S_ALL, H5S_ALL, H5P_DEFAULT, v.data());
  H5Sclose(space);
  H5Dclose(set);
  return v;
}
std::vector<double> ReadDoubles(hid_t file, const std::string& path, std::vector<hsize_t>* dims) {
  return ReadArray<double>(file, path, H5T_NATIVE_DOUBLE, dims);
}
std::vector<uint8_t> ReadBytes(hid_t file, const std::string& path, std::vector<hsize_t>* dims) {
  return ReadArray<uint8_t>(file, path, H5T_NATIVE_UINT8, dims);
}

long long ReadInt(hid_t file, const std::string& object, const std::string& name) {
  long long v = -999;
  const hid_t a = H5Aopen_by_name(file, object.c_str(), name.c_str(), H5P_DEFAULT, H5P_DEFAULT);
  EXPECT_GE(a, 0) << object << " " << name;
  H5Aread(a, H5T_NATIVE_LLONG, &v);
  H5Aclose(a);
  return v;
}

std::string ReadText(hid_t file, const std::string& object, const std::string& name) {
  const hid_t a = H5Aopen_by_name(file, object.c_str(), name.c_str(), H5P_DEFAULT, H5P_DEFAULT);
  EXPECT_GE(a, 0) << object << " " << name;
  const hid_t type = H5Aget_type(a);
  char* p = nullptr;
  H5Aread(a, type, &p);
  std::string s = p ? p : "";
  H5free_memory(p);
  H5Tclose(type);
  H5Aclose(a);
  return s;
}

// The C API reads back what the dataset holds: actions, images per camera, proprioception as
// LIBERO's ee_pos / ee_ori / gripper_states / robot_states, and the labels as attributes.
TEST(ExportHdf5, LiberoLayoutRoundTripsThroughTheHdf5CApi) {
  const std::string out = (fs::temp_directory_path() / ("fdb_h5_" + std::to_string(::getpid())) / "demos.hdf5").string();
  const ExportSummary s = ExportDataset({"libero-hdf5", DemoDir(), out, {}, false});
  const core::Dataset ds = core::OpenDataset(DemoDir());
  ASSERT_EQ(s.demos, 2);
  const hid_t file = H5Fopen(out.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  ASSERT_GE(file, 0);
  long long total = 0;
  for (int i = 0; i < 2; ++i) {
    const core::Episode e = core::LoadEpisode(ds, ds.metas[size_t(i)]);
    const std::string demo = "data/demo_" + std::to_string(i);
    total += e.length;
    EXPECT_EQ(ReadInt(file, demo, "num_samples"), e.length);
    EXPECT_EQ(ReadInt(file, demo, "success"), 1);
    EXPECT_EQ(ReadInt(file, demo, "episode_id"), e.id);
    EXPECT_EQ(ReadText(file, demo, "language_instruction"), e.instruction.empty() ? ds.info.tasks[0].instruction : e.instruction);
    std::vector<hsize_t> dims;
    const auto actions = ReadDoubles(file, demo + "/actions", &dims);
    ASSERT_EQ(dims, (std::vector<hsize_t>{hsize_t(e.length), 7}));
    for (int t = 0; t < e.length; ++t)
      for (int k = 0; k < 7; ++k) ASSERT_EQ(actions[size_t(t * 7 + k)], double(e.actions(t, k)));
    // each camera's frames, in the dataset's camera order
    for (size_t v = 0; v < ds.info.cameras.size(); ++v) {
      const auto frames = ReadBytes(file, demo + "/obs/" + ds.info.cameras[v] + "_rgb", &dims);
      ASSERT_EQ(dims, (std::vector<hsize_t>{hsize_t(e.length), 32, 32, 3}));
      const size_t frame = 32 * 32 * 3;
      for (int t = 0; t < e.length; t += 7)
        ASSERT_TRUE(std::equal(frames.begin() + long(size_t(t) * frame), frames.begin() + long(size_t(t + 1) * frame),
                               e.images->data.begin() + long((size_t(t) * ds.info.cameras.size() + v) * frame)))
            << "camera " << v << " step " << t;
    }
    const auto pos = ReadDoubles(file, demo + "/obs/ee_pos", &dims);
    const auto grip = ReadDoubles(file, demo + "/obs/gripper_states", &dims);
    const auto robot = ReadDoubles(file, demo + "/robot_states", &dims);
    ASSERT_EQ(dims, (std::vector<hsize_t>{hsize_t(e.length), 9}));
    for (int t = 0; t < e.length; ++t) {
      const auto p = e.proprio->row(t);
      EXPECT_NEAR(pos[size_t(3 * t)], p[0], 1e-6);
      EXPECT_NEAR(grip[size_t(2 * t)] - grip[size_t(2 * t + 1)], p[9], 1e-6);
      // the quaternion (x, y, z, w) gives back the recorded rotation columns
      const Eigen::Quaterniond q(robot[size_t(9 * t + 8)], robot[size_t(9 * t + 5)], robot[size_t(9 * t + 6)],
                                 robot[size_t(9 * t + 7)]);
      const Eigen::Matrix3d r = q.toRotationMatrix();
      for (int k = 0; k < 3; ++k) {
        EXPECT_NEAR(r(k, 0), p[3 + k], 1e-5) << t;
        EXPECT_NEAR(r(k, 1), p[6 + k], 1e-5) << t;
      }
    }
    const auto dones = ReadBytes(file, demo + "/dones", &dims), rewards = ReadBytes(file, demo + "/rewards", &dims);
    EXPECT_EQ(dones.back(), 1);
    EXPECT_EQ(rewards.back(), 1);
    EXPECT_EQ(dones.front(), 0);
  }
  EXPECT_EQ(ReadInt(file, "data", "total"), total);
  EXPECT_THAT(ReadText(file, "data", "problem_info"), HasSubstr(ds.info.tasks[0].instruction));
  EXPECT_EQ(ReadText(file, "data", "macros_image_convention"), "opencv");
  H5Fclose(file);
  fs::remove_all(fs::path(out).parent_path());
}

TEST(ExportHdf5, BadOptionsFailWithoutWritingAFile) {
  const std::string dir = (fs::temp_directory_path() / ("fdb_h5_bad_" + std::to_string(::getpid()))).string();
  const std::string out = dir + "/x.hdf5";
  auto refused = [&](const ExportConfig& c, const std::string& what) {
    try {
      ExportDataset(c);
      ADD_FAILURE() << "exported with " << what;
    } catch (const Error& e) {
      EXPECT_THAT(e.what(), HasSubstr(what));
    }
    EXPECT_FALSE(fs::exists(out));
  };
  refused({"robomimic-zarr", DemoDir(), out, {}, false}, "--format 'robomimic-zarr' is not known");
  refused({"libero-hdf5", DemoDir(), out, {42}, false}, "has no task 42");
  refused({"libero-hdf5", DemoDir(), out, {7}, false}, "no episode to export");  // listed, not recorded
  refused({"libero-hdf5", dir + "/missing", out, {}, false}, "missing");
  refused({"libero-hdf5", DemoDir(), "", {}, false}, "output file is required");
  fs::remove_all(dir);
}

// h5py, which LIBERO's and robomimic's loaders use, reads the layout (skipped, and said so,
// where Debian's python3-h5py is not installed)
TEST(ExportHdf5, H5pyReadsTheLayout) {
  if (std::system("/usr/bin/python3 -c 'import h5py' >/dev/null 2>&1") != 0)
    GTEST_SKIP() << "python3-h5py is not installed (scripts/install-deps.sh installs it)";
  const std::string out = (fs::temp_directory_path() / ("fdb_h5py_" + std::to_string(::getpid())) / "d.hdf5").string();
  ExportDataset({"libero-hdf5", DemoDir(), out, {}, false});
  const std::string script = out + ".py";
  core::WriteFileAtomic(script,
                        "import h5py, json, sys\n"
                        "f = h5py.File(sys.argv[1], 'r')\n"
                        "d = f['data']\n"
                        "demos = sorted(d.keys())\n"
                        "assert demos == ['demo_0', 'demo_1'], demos\n"
                        "assert d.attrs['total'] == sum(d[k].attrs['num_samples'] for k in demos)\n"
                        "info = json.loads(d.attrs['problem_info'])\n"
                        "assert info['language_instruction'], info\n"
                        "for k in demos:\n"
                        "    g = d[k]\n"
                        "    T = g.attrs['num_samples']\n"
                        "    assert g['actions'].shape == (T, 7), g['actions'].shape\n"
                        "    assert g['obs/agentview_rgb'].shape == (T, 32, 32, 3)\n"
                        "    assert g['obs/agentview_rgb'].dtype == 'uint8'\n"
                        "    assert g['obs/eye_in_hand_rgb'].shape == (T, 32, 32, 3)\n"
                        "    assert g['obs/ee_pos'].shape == (T, 3) and g['obs/gripper_states'].shape == (T, 2)\n"
                        "    assert g['dones'][-1] == 1 and g.attrs['success'] == 1\n"
                        "    assert isinstance(g.attrs['language_instruction'], str)\n"
                        "print('ok')\n");
  const std::string cmd = "/usr/bin/python3 " + script + " " + out + " > " + out + ".log 2>&1";
  EXPECT_EQ(std::system(cmd.c_str()), 0) << core::ReadFile(out + ".log");
  fs::remove_all(fs::path(out).parent_path());
}

}  // namespace
}  // namespace fdb::bench
