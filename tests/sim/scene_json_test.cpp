// SPDX-License-Identifier: Apache-2.0
// Scene files: round trip, the bundled office, and errors that name the file and the field.

#include <batdeck/sim/office.hpp>
#include <batdeck/sim/scene_json.hpp>
#include <gtest/gtest.h>

#include <string>

namespace {

using batdeck::sim::Scene;
using batdeck::sim::SceneError;

void expect_equal(const Scene& a, const Scene& b) {
    ASSERT_EQ(a.obstacles.size(), b.obstacles.size());
    EXPECT_EQ(a.corners.size(), b.corners.size());
    EXPECT_EQ(a.floor().name, b.floor().name);
    for (std::size_t i = 0; i < a.obstacles.size(); ++i) {
        const auto& p = a.obstacles[i];
        const auto& q = b.obstacles[i];
        EXPECT_EQ(p.name, q.name);
        EXPECT_EQ(p.shape, q.shape);
        EXPECT_EQ(a.materials[p.material].name, b.materials[q.material].name);
        EXPECT_NEAR((p.center - q.center).norm(), 0.0, 1e-9);
        EXPECT_NEAR((p.half - q.half).norm(), 0.0, 1e-9);
        EXPECT_NEAR(p.yaw, q.yaw, 1e-9);
        EXPECT_NEAR(p.z0, q.z0, 1e-9);
        EXPECT_NEAR(p.z1, q.z1, 1e-9);
        EXPECT_NEAR(p.radius, q.radius, 1e-9);
    }
}

TEST(SceneJson, RoundTripsTheOffice) {
    const Scene office = batdeck::sim::office_scene();
    const Scene back =
        batdeck::sim::scene_from_json(batdeck::sim::scene_to_json(office).dump(), "office.json");
    expect_equal(office, back);
}

TEST(SceneJson, TheBundledOfficeFileIsTheBuiltInOffice) {
    const Scene file = batdeck::sim::load_scene(std::string(BATDECK_TEST_SOURCE_DIR) +
                                                "/../examples/data/scenes/office.json");
    expect_equal(batdeck::sim::office_scene(), file);
}

std::string error_of(const std::string& text) {
    try {
        (void)batdeck::sim::scene_from_json(text, "room.json");
    } catch (const SceneError& e) { return e.what(); }
    return "no error";
}

const std::string area = R"("area": {"min": [0, 0], "max": [4, 3]})";

TEST(SceneJson, ErrorsNameTheFileAndTheField) {
    EXPECT_EQ(error_of("{" + area + R"(, "obstacles": [{"name": "w", "shape": "box",
        "material": "concreet", "center": [1, 1], "size": [1, 1], "z": [0, 2]}]})")
                  .rfind("room.json: obstacles[0].material: unknown material \"concreet\"", 0),
              0U);
    EXPECT_EQ(error_of("{" + area + R"(, "obstacles": [{"name": "w", "shape": "box",
        "material": "wood", "center": [1, 1], "z": [0, 2]}]})"),
              "room.json: obstacles[0].size: missing (an array of 2 numbers)");
    EXPECT_EQ(error_of("{" + area + R"(, "obstacles": [{"name": "leg", "shape": "cylinder",
        "material": "metal", "center": [1, 1], "radius": "thin", "z": [0, 2]}]})"),
              "room.json: obstacles[0].radius: must be a number, found string \"thin\"");
    EXPECT_EQ(error_of("{" + area + R"(, "obstacles": [{"name": "leg", "shape": "cylinder",
        "material": "metal", "center": [1, 1], "radus": 0.03, "z": [0, 2]}]})")
                  .rfind("room.json: obstacles[0].radus: unknown field", 0),
              0U);
    EXPECT_EQ(error_of("{" + area + R"(, "obstacles": [{"name": "t", "shape": "box",
        "material": "wood", "center": [1, 1], "size": [1, 1], "z": [2, 1]}]})"),
              "room.json: obstacles[0].z: must be [bottom, top] with 0 <= bottom < top");
    EXPECT_EQ(error_of(R"({"obstacles": []})"),
              "room.json: area: missing (an object with min and max corners)");
    EXPECT_EQ(error_of("{" + area + R"(, "materials": [{"name": "cork",
        "acoustic_reflection": 1.5, "optical_reflectance": 0.3}], "obstacles": []})")
                  .rfind("room.json: materials[0].acoustic_reflection: must be within 0 .. 1", 0),
              0U);
    // a syntax error: the line and column
    const std::string syntax = error_of("{\n  \"name\": \"x\",\n  \"area\": {,}\n}");
    EXPECT_EQ(syntax.rfind("room.json:3:", 0), 0U) << syntax;
    EXPECT_NE(syntax.find("invalid JSON"), std::string::npos);
}

TEST(SceneJson, AMissingFileIsNamed) {
    try {
        (void)batdeck::sim::load_scene("/no/such/room.json");
        FAIL();
    } catch (const SceneError& e) {
        EXPECT_EQ(std::string(e.what()), "/no/such/room.json: cannot open the file");
    }
}

TEST(SceneJson, UsersCanAddMaterials) {
    const Scene s = batdeck::sim::scene_from_json(
        "{" + area + R"(, "floor": "tiles", "materials": [{"name": "cork",
        "acoustic_reflection": 0.5, "optical_reflectance": 0.3, "soft": true}],
        "obstacles": [{"name": "board", "shape": "box", "material": "cork", "center": [2, 1],
        "size": [1, 0.02], "z": [0.5, 1.5], "yaw_deg": 30}]})",
        "room.json");
    ASSERT_EQ(s.obstacles.size(), 1U);
    EXPECT_EQ(s.materials[s.obstacles[0].material].name, "cork");
    EXPECT_TRUE(s.materials[s.obstacles[0].material].soft);
    EXPECT_EQ(s.floor().name, "tiles");
    EXPECT_NEAR(s.obstacles[0].yaw, M_PI / 6.0, 1e-12);
}

}  // namespace
