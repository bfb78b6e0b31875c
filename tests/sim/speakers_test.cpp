// Many virtual speakers (sim/speaker_params.hpp, sim/speaker_beads.hpp): speaker 0 is the
// committed fixtures' speaker byte for byte; other ids are other, reproducible heads within
// the documented ranges, with their own bead layouts (spacing, rigid beads still, seen by a
// view), blue lips, and the CLI refuses bad ids and bead counts.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <set>

#include "capture/recording.hpp"
#include "sim/simulate.hpp"
#include "sim/speaker_beads.hpp"
#include "sim/speaker_params.hpp"

namespace mother::sim {
namespace {

namespace fs = std::filesystem;
using json = nlohmann::json;

const fs::path kRoot = MOTHER_SOURCE_DIR;

Speaker* make(int64_t id, int beads = 32) {
  SpeakerOptions o;
  o.id = id;
  o.beads_count = beads;
  o.texture_size = 256;
  o.bead_diameter_mm = 5;
  return new Speaker(o);
}

PointArray rest_points(const Speaker& s, Mesh* mesh = nullptr) {
  Mesh local;
  PointArray p;
  s.pose(Articulators{}, mesh ? mesh : &local, &p);
  return p;
}

// Ids spread over the 63-bit range (fixed, so failures reproduce).
std::vector<int64_t> some_ids(int n) {
  std::vector<int64_t> ids;
  uint64_t x = 12345;
  while (int(ids.size()) < n) {
    x = x * 6364136223846793005ull + 1442695040888963407ull;
    const int64_t id = int64_t(x >> 33) + 1;
    ids.push_back(id);
  }
  return ids;
}

int run(const std::string& args, std::string* err) {
  const fs::path errf = fs::temp_directory_path() / ("mother_spk_err" + std::to_string(getpid()));
  const int rc =
      std::system((std::string(MOTHER_BIN) + " " + args + " 2> " + errf.string()).c_str());
  std::ifstream f(errf);
  err->assign(std::istreambuf_iterator<char>(f), {});
  fs::remove(errf);
  return WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
}

fs::path tmpdir(const std::string& tag) {
  const fs::path d = fs::temp_directory_path() / ("mother_spk_" + tag + std::to_string(getpid()));
  fs::create_directories(d);
  return d;
}

std::vector<capture::Frame> read_frames(const std::string& path, int n) {
  capture::RecordingReader r;
  std::vector<capture::Frame> out;
  if (!r.open(path).ok()) return out;
  capture::Frame f;
  while (int(out.size()) < n && r.read(&f).ok()) out.push_back(f);
  return out;
}

TEST(Speakers, SpeakerZeroIsTheCommittedFixtureByteForByte) {
  const fs::path mkv = kRoot / "fixtures/corpus.mkv", truth = kRoot / "fixtures/corpus.truth.json";
  if (!fs::exists(mkv)) GTEST_SKIP() << "fixtures/corpus.mkv not rendered";
  const fs::path d = tmpdir("zero");
  std::string err;
  ASSERT_EQ(run("simulate " + (kRoot / "fixtures/scenes/corpus.yaml").string() +
                    " --frames 2 --quiet --speaker 0 --beads 32 --out " + (d / "x.mkv").string() +
                    " --truth " + (d / "x.json").string(),
                &err),
            0)
      << err;
  const auto a = read_frames(mkv.string(), 2), b = read_frames((d / "x.mkv").string(), 2);
  ASSERT_EQ(b.size(), 2u);
  for (int i = 0; i < 2; ++i) EXPECT_EQ(a[i].payload, b[i].payload) << "frame " << i;
  std::ifstream fa(truth), fb(d / "x.json");
  const json ja = json::parse(fa), jb = json::parse(fb);
  EXPECT_FALSE(jb.contains("speaker"));  // the base speaker's truth is unchanged
  for (const char* k : {"point_names", "rigid", "rig", "articulator_names", "head_frame"})
    EXPECT_EQ(ja[k], jb[k]) << k;
  for (int i = 0; i < 2; ++i) EXPECT_EQ(ja["frames"][i].dump(), jb["frames"][i].dump()) << i;
  fs::remove_all(d);
}

TEST(Speakers, SameIdSameBytesOtherIdsOtherHeadsWithinTheRanges) {
  std::unique_ptr<Speaker> base(make(0)), a(make(7)), b(make(7));
  Mesh ma, mb;
  const PointArray pa = rest_points(*a, &ma), pb = rest_points(*b, &mb);
  ASSERT_EQ(pa.size(), 64u);
  for (size_t i = 0; i < pa.size(); ++i) ASSERT_EQ(pa[i], pb[i]) << i;
  ASSERT_EQ(ma.positions, mb.positions);
  EXPECT_EQ(cv::norm(ma.textures[0], mb.textures[0], cv::NORM_INF), 0.0);

  Mesh m0;
  const PointArray p0 = rest_points(*base, &m0);
  auto extent = [](const Mesh& m) {
    Eigen::Vector3f lo = m.positions[0], hi = lo;
    for (const auto& q : m.positions) lo = lo.cwiseMin(q), hi = hi.cwiseMax(q);
    return Eigen::Vector3f(hi - lo);
  };
  const Eigen::Vector3f e0 = extent(m0);
  const float width0 = (p0[32] - p0[33]).norm();  // L01-L02 mouth width
  std::set<std::string> skins;
  for (int64_t id : {1, 2, 3, 42, 1000, 987654321}) {
    std::unique_ptr<Speaker> s(make(id));
    Mesh m;
    const PointArray p = rest_points(*s, &m);
    // Lips and the lower incisors (same names for every speaker) sit elsewhere, and the head's
    // size differs.
    float moved = 0;
    for (int i = 32; i < 64; ++i) moved = std::max(moved, (p[i] - p0[i]).norm());
    EXPECT_GT(moved, 1.f) << "speaker " << id << " lips/LT barely differ from speaker 0";
    EXPECT_GT((extent(m) - e0).norm(), 3.f) << "speaker " << id << " has the base head's size";
    // Head size and proportions within ±15 %, the mouth within ±20 %.
    const Eigen::Vector3f e = extent(m).cwiseQuotient(e0);
    for (int k = 0; k < 3; ++k) {
      EXPECT_GT(e[k], 0.85f) << id << " axis " << k;
      EXPECT_LT(e[k], 1.15f) << id << " axis " << k;
    }
    EXPECT_NEAR((p[32] - p[33]).norm() / width0, 1.0, 0.2) << id;
    EXPECT_LT(p[62].norm(), 1e-6f);  // UT is the origin of every head frame
    skins.insert(std::to_string(cv::mean(m.textures[0])[0]));
  }
  EXPECT_GE(skins.size(), 5u) << "skin tones barely vary";
  // The drawn values stay in the documented ranges (sim/speaker.hpp).
  for (int64_t id : some_ids(300)) {
    const SpeakerParams p = SpeakerParams::draw(id);
    EXPECT_GE(p.head_length, 0.9f);
    EXPECT_LE(p.head_length, 1.1f);
    EXPECT_GE(p.lip_width, 0.88f);
    EXPECT_LE(p.lip_width, 1.14f);
    EXPECT_GE(p.gain[0], 0.75f);  // jaw opening
    EXPECT_LE(p.gain[0], 1.25f);
    EXPECT_LE(std::fabs(p.condyle_dx_mm), 5.f);
    EXPECT_GE(srgb_blueness(p.lip_rgb), 0.25f) << id;
  }
}

// Beads of a rest pose: centres, and the rigid flags.
void check_spacing(const Speaker& s, const std::string& what) {
  const PointArray p = rest_points(s);
  const int k = s.bead_count();
  ASSERT_EQ(int(p.size()), k + 32) << what;
  ASSERT_EQ(int(s.names().size()), k + 32);
  int rigid = 0;
  for (int b = 0; b < k; ++b) rigid += s.rigid()[b];
  EXPECT_EQ(rigid, head::rigid_bead_count(k)) << what;
  EXPECT_GE(rigid, 5);
  int midline = 0;
  for (int b = 0; b < k; ++b) {
    EXPECT_GT(p[b].y(), -1.f) << what << " " << s.names()[b];
    midline += std::fabs(p[b].y()) < 6.f;
    for (int c = b + 1; c < k; ++c)
      EXPECT_GE((p[b] - p[c]).norm(), head::kMinBeadSpacingMm)
          << what << " " << s.names()[b] << "-" << s.names()[c];
    for (int l = k; l < k + 30; ++l)  // off the lips' make-up
      EXPECT_GT((p[b] - p[l]).norm(), 4.f) << what << " " << s.names()[b] << " on the lips";
  }
  EXPECT_GE(midline, 2) << what;
}

TEST(Speakers, BeadsAreSpacedOnTheRestSkin) {
  for (int64_t id : some_ids(20)) {
    std::unique_ptr<Speaker> s(make(id));
    check_spacing(*s, "speaker " + std::to_string(id));
  }
  for (int k : {20, 40})
    for (int64_t id : {0, 5, 77}) {
      std::unique_ptr<Speaker> s(make(id, k));
      check_spacing(*s, "speaker " + std::to_string(id) + " K " + std::to_string(k));
      EXPECT_EQ(s->names()[k - 1], k == 20 ? "B20" : "B40");
      EXPECT_EQ(s->names()[k], "L01");
      EXPECT_EQ(s->names().back(), "LT");
    }
}

TEST(Speakers, RigidBeadsStayChinBeadsMove) {
  Articulators open, protruded, spread, raised;
  open.jaw_rotation_deg = 25, open.jaw_forward_mm = 3;
  protruded.lip_protrusion_mm = 10, protruded.lip_spread = -1;
  spread.lip_spread = 1, spread.lip_closure = 1, spread.cheek_puff = 1;
  raised.lower_lip_raise_mm = 8, raised.upper_lip_raise_mm = 5, raised.larynx_mm = 5;
  for (auto [id, k] : std::vector<std::pair<int64_t, int>>{{3, 32}, {11, 20}, {2024, 40}}) {
    std::unique_ptr<Speaker> s(make(id, k));
    const PointArray rest = rest_points(*s);
    Mesh m;
    PointArray po, pp, ps, pr;
    s->pose(open, &m, &po);
    s->pose(protruded, &m, &pp);
    s->pose(spread, &m, &ps);
    s->pose(raised, &m, &pr);
    int chin = 0;
    for (int b = 0; b < k; ++b) {
      const float mo = (po[b] - rest[b]).norm(), mp = (pp[b] - rest[b]).norm();
      const float most = std::max({mo, mp, (ps[b] - rest[b]).norm(), (pr[b] - rest[b]).norm()});
      if (s->rigid()[b]) {
        EXPECT_LT(std::max(mo, mp), 1e-4f) << id << " " << s->names()[b];
        EXPECT_LT(most, 1e-4f) << id << " " << s->names()[b];
      } else {
        EXPECT_GT(most, 0.3f) << id << " " << s->names()[b] << " never moves";
        if (rest[b].z() < -20.f && rest[b].x() > -30.f) {
          ++chin;
          EXPECT_GT(mo, 3.f) << id << " " << s->names()[b] << " does not follow the jaw";
        }
      }
    }
    EXPECT_GE(chin, 2) << id;
  }
}

// A rest-posture corpus frame of speaker `id`: every bead is seen by a view, lips are blue.
TEST(Speakers, RenderedBeadsAreSeenAndLipsStayBlue) {
  Scene scene;
  std::string why;
  ASSERT_TRUE(load_scene((kRoot / "fixtures/scenes/corpus.yaml").string(), &scene, &why)) << why;
  scene.frames = 1;
  scene.postures.resize(1);
  scene.postures[0].articulators = Articulators{};
  scene.rig.sensor.noise_sigma = 0;
  for (auto [id, k] :
       std::vector<std::pair<int64_t, int>>{{1, 32}, {8, 32}, {99, 40}, {4242, 20}}) {
    scene.speaker.id = id;
    scene.speaker.beads_count = k;
    scene.speaker.texture_size = 512;
    FrameSimulator fs(scene, 2);
    cv::Mat bgr;
    TruthFrame t;
    fs.render(0, &bgr, &t);
    if (id == 1) {  // the same speaker again: the same picture, byte for byte
      FrameSimulator again(scene, 1);
      cv::Mat bgr2;
      again.render(0, &bgr2, nullptr);
      EXPECT_EQ(cv::norm(bgr, bgr2, cv::NORM_INF), 0.0);
    }
    ASSERT_EQ(int(t.direct.size()), k + 32);
    int seen = 0;
    for (int b = 0; b < k; ++b) {
      const bool v = t.direct[b].has_value() || t.mirror[b].has_value();
      seen += v;
      EXPECT_TRUE(v) << "speaker " << id << " " << fs.speaker().names()[b] << " seen by no view";
    }
    // Lip make-up on the most anterior lines (L25..L30) in the direct view.
    int blue = 0, n = 0;
    for (int l = k + 24; l < k + 30; ++l) {
      if (!t.direct[l]) continue;
      const cv::Vec3b c =
          bgr.at<cv::Vec3b>(int(std::lround(t.direct[l]->y())), int(std::lround(t.direct[l]->x())));
      const double bl = (c[0] - std::max(c[1], c[2])) / std::max(1.0, double(c[0] + c[1] + c[2]));
      ++n;
      blue += bl >= 0.12;
      EXPECT_GE(bl, 0.12) << "speaker " << id << " " << fs.speaker().names()[l];
    }
    EXPECT_GE(n, 4) << id;
  }
}

TEST(Speakers, HabitsChangeTheScriptOfOtherSpeakersOnly) {
  Scene scene;
  std::string why;
  ASSERT_TRUE(load_scene((kRoot / "fixtures/scenes/corpus.yaml").string(), &scene, &why)) << why;
  const Articulators a0 = scene.script_at(0).articulators;  // [a]
  EXPECT_FLOAT_EQ(a0.jaw_rotation_deg, phoneme_target("a").jaw_rotation_deg);
  scene.speaker.id = 31;
  const SpeakerParams p = SpeakerParams::draw(31);
  const Articulators a = scene.script_at(0).articulators;
  EXPECT_NEAR(a.jaw_rotation_deg, p.gain[0] * a0.jaw_rotation_deg + p.offset[0], 1e-4);
  EXPECT_NE(a.jaw_rotation_deg, a0.jaw_rotation_deg);
}

TEST(Speakers, TruthCarriesTheSpeakerAndItsPoints) {
  const fs::path d = tmpdir("truth");
  std::string err;
  const std::string scene = (kRoot / "fixtures/scenes/corpus.yaml").string();
  ASSERT_EQ(run("simulate " + scene + " --frames 1 --quiet --speaker 5 --beads 24 --out " +
                    (d / "a.mkv").string() + " --truth " + (d / "a.json").string(),
                &err),
            0)
      << err;
  std::ifstream f(d / "a.json");
  const json t = json::parse(f);
  ASSERT_EQ(t["point_names"].size(), 56u);
  EXPECT_EQ(t["point_names"][23], "B24");
  EXPECT_EQ(t["point_names"][24], "L01");
  EXPECT_EQ(t["rigid"].size(), 56u);
  int rigid = 0;
  for (const auto& r : t["rigid"]) rigid += r.get<bool>();
  EXPECT_EQ(rigid, head::rigid_bead_count(24));
  EXPECT_EQ(t["speaker"]["id"], 5);
  EXPECT_EQ(t["speaker"]["beads_count"], 24);
  EXPECT_TRUE(t["speaker"]["shape"].contains("head_length"));
  EXPECT_TRUE(t["speaker"]["articulation"]["gain"].contains("jaw_rotation_deg"));
  EXPECT_EQ(t["frames"][0]["points_in_head"].size(), 56u);
  EXPECT_EQ(t["frames"][0]["points_px"]["mirror"].size(), 56u);
  // 32 beads: the names model/ reads, whoever the speaker.
  ASSERT_EQ(run("simulate " + scene + " --frames 1 --quiet --speaker 5 --out " +
                    (d / "b.mkv").string() + " --truth " + (d / "b.json").string(),
                &err),
            0)
      << err;
  std::ifstream g(d / "b.json");
  const json u = json::parse(g);
  EXPECT_EQ(u["point_names"], json(Speaker::point_names()));
  EXPECT_EQ(u["speaker"]["beads_count"], 32);
  fs::remove_all(d);
}

TEST(Speakers, BadIdsAndBeadCountsAreRefused) {
  const fs::path d = tmpdir("bad");
  const std::string scene = (kRoot / "fixtures/scenes/corpus.yaml").string();
  const std::string out = " --frames 1 --quiet --out " + (d / "x.mkv").string();
  std::string err;
  EXPECT_EQ(run("simulate " + scene + out + " --beads 19", &err), 2);
  EXPECT_NE(err.find("--beads"), std::string::npos) << err;
  EXPECT_NE(err.find("beads_count"), std::string::npos) << err;
  EXPECT_EQ(run("simulate " + scene + out + " --beads 41", &err), 2);
  EXPECT_NE(err.find("--beads"), std::string::npos) << err;
  EXPECT_EQ(run("simulate " + scene + out + " --speaker -3", &err), 2);
  EXPECT_NE(err.find("--speaker"), std::string::npos) << err;
  EXPECT_NE(err.find("speaker.id"), std::string::npos) << err;
  // The same in a scene file.
  for (const auto& [body, key] : std::vector<std::pair<std::string, std::string>>{
           {"speaker: {id: -1}", "speaker.id"},
           {"speaker: {beads_count: 50}", "speaker.beads_count"},
           {"speaker: {beads_count: 19}", "speaker.beads_count"}}) {
    const fs::path y = d / "s.yaml";
    std::ofstream(y) << body << "\nmotion: {postures: [{phoneme: a, frames: 1}]}\n";
    EXPECT_EQ(run("simulate " + y.string() + out, &err), 2) << body;
    EXPECT_NE(err.find(key), std::string::npos) << body << ": " << err;
  }
  fs::remove_all(d);
}

}  // namespace
}  // namespace mother::sim
