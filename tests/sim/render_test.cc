#include "sim/render.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <thread>
#include <malloc.h>
#include <unistd.h>

#include <opencv2/videoio.hpp>

#include "core/error.h"
#include "core/files.h"
#include "sim/video.h"
#include "sim/world.h"
#include "tests/sim/fixture.h"

namespace fdb::sim {
namespace {

class RenderTest : public testing::MujocoTest {};

constexpr char kColourScene[] = R"(
<mujoco>
  <visual><global offwidth="256" offheight="256"/></visual>
  <worldbody>
    <light pos="0 0 3" dir="0 0 -1"/>
    <geom type="plane" size="2 2 0.1" rgba="0.5 0.5 0.5 1"/>
    <body name="red" pos="0.3 0.2 0.05"><geom type="box" size="0.05 0.05 0.05" rgba="1 0 0 1"/></body>
    <body name="blue" pos="-0.3 -0.1 0.05"><geom type="sphere" size="0.05" rgba="0 0 1 1"/></body>
    <camera name="cam" pos="0 -1.2 1.0" xyaxes="1 0 0 0 0.64 0.77" fovy="45"/>
  </worldbody>
</mujoco>)";

TEST_F(RenderTest, KnownColourObjectAppearsWhereItsProjectionSays) {
  ModelPtr m = LoadModelFromString(kColourScene);
  DataPtr d = MakeData(m.get());
  mj_forward(m.get(), d.get());
  auto renderer = MakeOsMesaRenderer(m.get(), 256, 256);
  Image img;
  renderer->Render(m.get(), d.get(), "cam", &img);
  ASSERT_EQ(img.width, 256);
  ASSERT_EQ(img.rgb.size(), 256u * 256u * 3u);
  struct Case {
    const char* body;
    int channel;
  } cases[] = {{"red", 0}, {"blue", 2}};
  for (const Case& c : cases) {
    const double* p = d->xpos + 3 * mj_name2id(m.get(), mjOBJ_BODY, c.body);
    double col, row;
    ASSERT_TRUE(ProjectToPixel(m.get(), d.get(), "cam", p, 256, 256, &col, &row));
    const uint8_t* px = img.pixel(static_cast<int>(col), static_cast<int>(row));
    // the object's own channel dominates (shading darkens it, but never tints it)
    EXPECT_GT(px[c.channel], 80) << c.body << " at " << col << "," << row;
    for (int ch = 0; ch < 3; ++ch) {
      if (ch != c.channel) {
        EXPECT_LT(3 * px[ch], px[c.channel]) << c.body << " channel " << ch;
      }
    }
  }
  // a floor pixel far from both objects is grey
  const uint8_t* corner = img.pixel(128, 250);
  EXPECT_NEAR(corner[0], corner[1], 10);
  EXPECT_NEAR(corner[1], corner[2], 10);
}

TEST_F(RenderTest, AgentviewOfTheTaskSceneShowsTheTable) {
  const Scene& scene = testing::Libero0Scene();
  Env env(scene);
  env.Reset(0);
  auto renderer = MakeOsMesaRenderer(scene.model(), 256, 256);
  Image img;
  renderer->Render(scene.model(), env.data(), "agentview", &img);
  // the soup can (red) projects onto a reddish pixel
  const double* p = env.data()->xpos + 3 * scene.body("alphabet_soup");
  double col, row;
  ASSERT_TRUE(ProjectToPixel(scene.model(), env.data(), "agentview", p, 256, 256, &col, &row));
  ASSERT_GE(col, 0);
  ASSERT_LT(col, 256);
  const uint8_t* px = img.pixel(static_cast<int>(col), static_cast<int>(row));
  EXPECT_GT(px[0], px[1] + 40) << "expected the red can at " << col << "," << row;
  renderer->Render(scene.model(), env.data(), "eye_in_hand", &img);
  EXPECT_EQ(img.width, 256);
}

TEST_F(RenderTest, MultisamplesAreTheScenesUnlessAskedAndAnotherCountIsTheSameAsTheScenesOwn) {
  ModelPtr m = LoadModelFromString(kColourScene);
  DataPtr d = MakeData(m.get());
  mj_forward(m.get(), d.get());
  EXPECT_EQ(m->vis.quality.offsamples, 4);  // MuJoCo's default, which the scenes keep
  auto scene_count = MakeOsMesaRenderer(m.get(), 64, 64);
  auto none = MakeOsMesaRenderer(m.get(), 64, 64, 0);
  EXPECT_EQ(scene_count->Samples(), 4);
  EXPECT_EQ(none->Samples(), 0);
  EXPECT_EQ(NullRenderer().Samples(), 0);
  Image a, b, c;
  scene_count->Render(m.get(), d.get(), "cam", &a);
  none->Render(m.get(), d.get(), "cam", &b);
  EXPECT_NE(a.rgb, b.rgb) << "the box's and the sphere's edges are drawn otherwise";
  // a model that itself says offsamples="0" renders the same bytes as the count asked of a
  // renderer on the default model (which renders through a copy of the model)
  std::string zero_xml = kColourScene;
  zero_xml.replace(zero_xml.find("<visual>"), 8, "<visual><quality offsamples=\"0\"/>");
  ModelPtr m0 = LoadModelFromString(zero_xml.c_str());
  DataPtr d0 = MakeData(m0.get());
  mj_forward(m0.get(), d0.get());
  auto own_zero = MakeOsMesaRenderer(m0.get(), 64, 64);
  EXPECT_EQ(own_zero->Samples(), 0);
  own_zero->Render(m0.get(), d0.get(), "cam", &c);
  EXPECT_EQ(c.rgb, b.rgb);
  EXPECT_EQ(m->vis.quality.offsamples, 4) << "the shared model is left as it was";
  for (int bad : {-2, 17}) {
    EXPECT_THAT([&] { MakeOsMesaRenderer(m.get(), 64, 64, bad); },
                ::testing::ThrowsMessage<Error>(::testing::HasSubstr("multisamples must be -1 (the scene's) or in [0, 16], got " +
                                                                     std::to_string(bad))));
  }
}

// Collection renders on every worker thread at once (each worker its own renderers), and the
// renderers take turns in GL (sim/render.cc): images rendered by two threads at once are the ones
// each renderer gives alone, with multisampled and plain renderers of two sizes interleaved.
TEST_F(RenderTest, TwoThreadsRenderingAtOnceGiveTheImagesEachGivesAlone) {
  const Scene& scene = testing::Libero0Scene();
  constexpr int kStates = 6, kRounds = 4;
  std::vector<std::unique_ptr<Env>> envs;
  for (int s = 0; s < kStates; ++s) {
    envs.push_back(std::make_unique<Env>(scene));
    envs.back()->Reset(uint64_t(s));
  }
  struct Lane {
    int size, samples;
    std::vector<Image> alone, together;
  };
  std::vector<Lane> lanes = {{64, 0, {}, {}}, {96, kSceneSamples, {}, {}}};
  const char* cameras[] = {"agentview", "eye_in_hand"};
  auto run = [&](Lane& lane, std::vector<Image>* out) {
    auto r = MakeOsMesaRenderer(scene.model(), lane.size, lane.size, lane.samples);
    for (int round = 0; round < kRounds; ++round)
      for (int s = 0; s < kStates; ++s)
        for (const char* cam : cameras) r->Render(scene.model(), envs[size_t(s)]->data(), cam, &out->emplace_back());
  };
  for (Lane& lane : lanes) run(lane, &lane.alone);
  std::thread other([&] { run(lanes[1], &lanes[1].together); });
  run(lanes[0], &lanes[0].together);
  other.join();
  for (const Lane& lane : lanes) {
    ASSERT_EQ(lane.together.size(), size_t(kRounds * kStates * 2));
    for (size_t i = 0; i < lane.alone.size(); ++i) {
      EXPECT_EQ(lane.together[i].width, lane.size);
      EXPECT_TRUE(lane.together[i].rgb == lane.alone[i].rgb) << lane.size << " px, image " << i;
    }
    // the states differ, so the images do (the comparison above is not of blank frames)
    EXPECT_NE(lane.alone[0].rgb, lane.alone[2].rgb);
  }
}

TEST_F(RenderTest, NullRendererRendersNothing) {
  NullRenderer r;
  Image img;
  img.width = 3;
  r.Render(nullptr, nullptr, "cam", &img);
  EXPECT_FALSE(r.enabled());
  EXPECT_EQ(img.width, 0);
}

TEST_F(RenderTest, WrittenVideoDecodesToTheExpectedFrameCount) {
  ModelPtr m = LoadModelFromString(kColourScene);
  DataPtr d = MakeData(m.get());
  auto renderer = MakeOsMesaRenderer(m.get(), 128, 128);
  const std::string path =
      (std::filesystem::temp_directory_path() / ("fdb_video_" + std::to_string(getpid()) + ".mp4"))
          .string();
  {
    VideoWriter video(path, 128, 128, 20.0);
    Image img;
    for (int i = 0; i < 17; ++i) {
      d->qpos[0] = 0;  // a static scene; frames still count
      mj_forward(m.get(), d.get());
      renderer->Render(m.get(), d.get(), "cam", &img);
      video.Write(img, "step " + std::to_string(i));
    }
    EXPECT_FALSE(std::filesystem::exists(path)) << "published before Close()";
    video.Close();
  }
  EXPECT_EQ(CountVideoFrames(path), 17);
  // the container holds an H.264 stream ("avc1" in the MP4 sample description)
  std::ifstream in(path, std::ios::binary);
  std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_NE(bytes.find("avc1"), std::string::npos);
  // whole, and not once cut short (as by a full disk) or with a box running past the end
  EXPECT_EQ(Mp4Problem(path), "");
  const std::string cut = path + ".cut.mp4";
  for (size_t keep : {bytes.size() - 1, bytes.size() / 2, size_t(20), size_t(3)}) {
    core::WriteFileAtomic(cut, bytes.substr(0, keep));
    EXPECT_NE(Mp4Problem(cut), "") << keep << " of " << bytes.size() << " bytes";
  }
  EXPECT_THAT(Mp4Problem(path + ".missing"), ::testing::HasSubstr("cannot be read"));
  std::filesystem::remove(cut);
  std::filesystem::remove(path);
}

// The encoder's known answer and its determinism: a flat colour decodes to itself (the RGB ->
// YUV conversion's order and range), and the same frames give the same bytes whatever the heap
// held and whether encoded alone or by two threads at once (bench_test's merged-shards test and
// mpi.small compare videos byte for byte).
TEST_F(RenderTest, VideoDecodesToItsColoursAndTheSameFramesGiveTheSameBytesWhateverTheHeapHeld) {
  const std::string dir = (std::filesystem::temp_directory_path() / ("fdb_video_det_" + std::to_string(getpid()))).string();
  // 30 frames of 64 x 64: a flat colour, then a textured square moving across a gradient
  auto encode = [](const std::string& path) {
    VideoWriter video(path, 64, 64, 10.0);
    Image img{64, 64, std::vector<uint8_t>(64 * 64 * 3)};
    for (int t = 0; t < 30; ++t) {
      for (int y = 0; y < 64; ++y)
        for (int x = 0; x < 64; ++x) {
          uint8_t* p = img.rgb.data() + 3 * (y * 64 + x);
          if (t == 0) {
            p[0] = 230, p[1] = 40, p[2] = 30;
            continue;
          }
          const bool square = std::abs(x - t - 16) < 12 && std::abs(y - 30) < 12;
          const int texture = ((x * 37 + y * 91) ^ (x * y)) & 63;
          p[0] = uint8_t(square ? 40 + 2 * texture : 4 * x);
          p[1] = uint8_t(square ? 200 - texture : 3 * y);
          p[2] = uint8_t(square ? 60 + texture : 128 + x - y);
        }
      video.Write(img, t > 0 ? "t=" + std::to_string(t) : "");
    }
    video.Close();
    std::ifstream in(path, std::ios::binary);
    return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  };
  const std::string alone = encode(dir + "/alone.mp4");
  // whatever the heap held before: glibc fills fresh and freed blocks with these bytes (x264's
  // AVX-512 code read such memory, and its bytes reached the video)
  for (int perturb : {0x55, 0xaa}) {
    mallopt(M_PERTURB, perturb);
    const std::string dirty = encode(dir + "/dirty.mp4");
    mallopt(M_PERTURB, 0);
    EXPECT_EQ(dirty, alone) << "with the heap's bytes " << perturb;
  }
  std::string a, b;
  std::thread ta([&] { a = encode(dir + "/a.mp4"); }), tb([&] { b = encode(dir + "/b.mp4"); });
  ta.join();
  tb.join();
  EXPECT_EQ(a, alone);
  EXPECT_EQ(b, alone);

  cv::VideoCapture cap(dir + "/alone.mp4", cv::CAP_FFMPEG);
  ASSERT_TRUE(cap.isOpened());
  cv::Mat first;  // BGR; frame 0 is the flat colour without a caption
  ASSERT_TRUE(cap.read(first));
  ASSERT_EQ(first.cols, 64);
  ASSERT_EQ(first.rows, 64);
  const cv::Vec3b centre = first.at<cv::Vec3b>(32, 32);
  EXPECT_NEAR(centre[2], 230, 4);  // red
  EXPECT_NEAR(centre[1], 40, 4);
  EXPECT_NEAR(centre[0], 30, 4);
  EXPECT_EQ(CountVideoFrames(dir + "/alone.mp4"), 30);

  for (auto [w, h] : {std::pair{63, 48}, std::pair{64, 0}}) {
    try {
      VideoWriter bad(dir + "/odd.mp4", w, h);
      ADD_FAILURE() << w << "x" << h << " accepted";
    } catch (const fdb::Error& e) {
      EXPECT_THAT(e.what(), ::testing::HasSubstr("odd.mp4"));
      EXPECT_THAT(e.what(), ::testing::HasSubstr("even frame size"));
    }
  }
  EXPECT_FALSE(std::filesystem::exists(dir + "/odd.mp4"));
  std::filesystem::remove_all(dir);
}

TEST_F(RenderTest, AbandonedVideoLeavesNoFile) {
  const std::string path = (std::filesystem::temp_directory_path() / "fdb_abandoned.mp4").string();
  {
    VideoWriter video(path, 64, 64);
    Image img{64, 64, std::vector<uint8_t>(64 * 64 * 3, 100)};
    video.Write(img);
  }
  EXPECT_FALSE(std::filesystem::exists(path));
}

}  // namespace
}  // namespace fdb::sim
