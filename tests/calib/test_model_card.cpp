// Reduced-model card: round trip, the committed default card, and the error messages for bad cards.
#include <gtest/gtest.h>

#include <filesystem>
#include <string>

#include "auger/calib/model_card.hpp"
#include "auger/core/error.hpp"
#include "auger/io/schema.hpp"
#include "auger/reduced/steady_state.hpp"

namespace {

using namespace auger::calib;

ReducedModelCard sample_card() {
  ReducedModelCard c;
  c.name = "round-trip";
  c.provenance.source = "unit test";
  c.provenance.method = "planted";
  c.provenance.date = "2026-12-13";
  c.provenance.notes = "with \"quotes\" and\nnewline";
  c.provenance.code_commit = "0123abc";
  c.parameters.cells_per_pitch = 3;
  c.parameters.volumetric_efficiency = 0.1 + 0.2;  // not exactly representable in short decimal
  c.parameters.backflow_coefficient = 1.0 / 3.0;
  c.parameters.clearance_leak = {true, 0.0123, 0.07};
  c.parameters.centrifugal_roll_off = {true, 1.1, 0.5};
  c.parameters.efficiency_speed_slope = -0.07;
  c.parameters.reference_speed_rpm = 90.0;
  return c;
}

TEST(ModelCard, RoundTripIsExact) {
  const ReducedModelCard in = sample_card();
  const ReducedModelCard out = parse_reduced_model_card(format_reduced_model_card(in), "memory");
  EXPECT_EQ(out.name, in.name);
  EXPECT_EQ(out.provenance.notes, in.provenance.notes);
  EXPECT_EQ(out.provenance.code_commit, "0123abc");
  EXPECT_EQ(out.parameters.cells_per_pitch, 3);
  EXPECT_EQ(out.parameters.volumetric_efficiency, in.parameters.volumetric_efficiency);  // bit-exact doubles
  EXPECT_EQ(out.parameters.backflow_coefficient, in.parameters.backflow_coefficient);
  EXPECT_TRUE(out.parameters.clearance_leak.enabled);
  EXPECT_EQ(out.parameters.clearance_leak.leak_mass_flow_kg_s, 0.0123);
  EXPECT_TRUE(out.parameters.centrifugal_roll_off.enabled);
  EXPECT_EQ(out.parameters.efficiency_speed_slope, -0.07);
  EXPECT_EQ(out.parameters.reference_speed_rpm, 90.0);
  EXPECT_FALSE(out.parameters.intake_saturation.enabled);
  EXPECT_EQ(out.parameters.geometry.tube_diameter_m, in.parameters.geometry.tube_diameter_m);
}

TEST(ModelCard, FileRoundTrip) {
  const std::filesystem::path path = std::filesystem::path(AUGER_BINARY_DIR) / "test_model_card_roundtrip.toml";
  write_reduced_model_card(sample_card(), path);
  EXPECT_EQ(read_reduced_model_card(path).parameters.backflow_coefficient, 1.0 / 3.0);
  std::filesystem::remove(path);
  EXPECT_THROW(read_reduced_model_card(path), auger::IoError);
}

TEST(ModelCard, CommittedDefaultCardGivesTheStudysFlow) {
  const ReducedModelCard card =
      read_reduced_model_card(std::filesystem::path(AUGER_SOURCE_DIR) / "models/reduced/wheat_flour_default.toml");
  EXPECT_EQ(card.name, "wheat-flour-default");
  // 0.805 kg/s measured at 100 r/min (reference study, section 3.2.1); the card is hand-set to it (0.1 % slack for
  // the rounding of 0.933 and the intake deficit).
  EXPECT_NEAR(auger::reduced::predict_steady_mass_flow(card.parameters, 100.0), 0.805, 0.805e-3);
}

TEST(ModelCard, MisspeltKeyIsNamedWithASuggestion) {
  std::string text = format_reduced_model_card(sample_card());
  const std::string key = "volumetric_efficiency";
  text.replace(text.find(key), key.size(), "volumetric_eficiency");
  try {
    parse_reduced_model_card(text, "card.toml");
    FAIL() << "expected InputError";
  } catch (const auger::InputError& e) {
    EXPECT_NE(e.what_wrong().find("volumetric_eficiency"), std::string::npos);
    EXPECT_NE(e.fix().find("volumetric_efficiency"), std::string::npos);
  }
}

TEST(ModelCard, InvalidValuesAndSyntaxAreInputErrors) {
  std::string text = format_reduced_model_card(sample_card());
  const std::string key = "max_fill = 1.0";
  ASSERT_NE(text.find(key), std::string::npos);
  std::string bad_value = text;
  bad_value.replace(bad_value.find(key), key.size(), "max_fill = -2.0");
  EXPECT_THROW(parse_reduced_model_card(bad_value, "card.toml"), auger::InputError);
  std::string bad_type = text;
  bad_type.replace(bad_type.find(key), key.size(), "max_fill = 'full'");
  EXPECT_THROW(parse_reduced_model_card(bad_type, "card.toml"), auger::InputError);
  EXPECT_THROW(parse_reduced_model_card("[card\nkind = 1", "card.toml"), auger::InputError);
}

// Found while fuzzing (tests/fuzz/fuzz_model_card): values the reader accepted although they break the model.
TEST(ModelCard, NonFiniteHugeAndNarrowedValuesAreRefused) {
  const std::string text = format_reduced_model_card(sample_card());
  const auto with = [&](const std::string& key_line, const std::string& replacement) {
    std::string t = text;
    const auto at = t.find(key_line);
    EXPECT_NE(at, std::string::npos) << key_line;
    if (at != std::string::npos) t.replace(at, key_line.size(), replacement);
    return t;
  };
  // inf passes validate()'s ">= 0" but is not a usable back-flow coefficient.
  EXPECT_THROW(parse_reduced_model_card(with("backflow_coefficient = ", "backflow_coefficient = inf #"), "c.toml"),
               auger::InputError);
  EXPECT_THROW(parse_reduced_model_card(with("max_fill = 1.0", "max_fill = nan"), "c.toml"), auger::InputError);
  // 2^32 + 3 used to be narrowed to int 3 and accepted.
  EXPECT_THROW(parse_reduced_model_card(with("cells_per_pitch = 3", "cells_per_pitch = 4294967299"), "c.toml"),
               auger::InputError);
  // A 1 km screw at 64 cells per 0.1 m pitch would ask for 640 000 cells.
  EXPECT_THROW(parse_reduced_model_card(with("screw_length_m = 1.0", "screw_length_m = 1000.0"), "c.toml"),
               auger::InputError);
  EXPECT_THROW(parse_reduced_model_card(std::string(2u << 20, '#'), "big.toml"), auger::InputError);
}

// Contact inputs and terms: written, read back exactly, and evaluated as theta_card + c (x - x_ref) / x_scale
// (recomputed here by hand).
TEST(ModelCard, ContactTermsRoundTripAndResolve) {
  ReducedModelCard in = sample_card();
  in.contacts = {{"friction_pp", 0.5, 0.2, ""}, {"surface_energy_pp_j_m2", 0.05, 0.025, "J/m^2"}};
  in.contact_terms = {{"volumetric_efficiency", "friction_pp", -0.04},
                      {"volumetric_efficiency", "surface_energy_pp_j_m2", 0.01},
                      {"centrifugal_roll_off.strength", "friction_pp", 0.2}};
  const ReducedModelCard out = parse_reduced_model_card(format_reduced_model_card(in), "memory");
  ASSERT_EQ(out.contacts.size(), 2u);
  ASSERT_EQ(out.contact_terms.size(), 3u);
  EXPECT_EQ(out.contacts[1].unit, "J/m^2");
  EXPECT_EQ(out.contact_terms[2].parameter, "centrifugal_roll_off.strength");

  // At the reference point the card's own parameters.
  const auto at_ref = resolve_card_parameters(out, {});
  EXPECT_EQ(at_ref.volumetric_efficiency, in.parameters.volumetric_efficiency);
  // friction_pp = 0.7 (one scale up), surface energy 0.025 (one scale down), and a direct max_fill setting.
  const auto p = resolve_card_parameters(out, {{"friction_pp", 0.7}, {"surface_energy_pp_j_m2", 0.025}, {"max_fill", 0.9}});
  EXPECT_NEAR(p.volumetric_efficiency, in.parameters.volumetric_efficiency - 0.04 - 0.01, 1e-15);
  EXPECT_NEAR(p.centrifugal_roll_off.strength, in.parameters.centrifugal_roll_off.strength + 0.2, 1e-15);
  EXPECT_EQ(p.max_fill, 0.9);
  // A misspelt contact is suggested; a setting that breaks the model is refused.
  try {
    resolve_card_parameters(out, {{"friction_p", 0.6}});
    FAIL() << "expected InputError";
  } catch (const auger::InputError& e) {
    EXPECT_NE(e.fix().find("friction_pp"), std::string::npos) << e.fix();
  }
  EXPECT_THROW(resolve_card_parameters(out, {{"friction_pp", 100.0}}), auger::InputError);  // eta0 < 0
}

TEST(ModelCard, ContactTermOnAnUndeclaredContactIsRefused) {
  ReducedModelCard in = sample_card();
  in.contacts = {{"friction_pp", 0.5, 0.2, ""}};
  in.contact_terms = {{"volumetric_efficiency", "friction_pp", -0.04}};
  std::string text = format_reduced_model_card(in);
  // toml++ writes literal ('...') or basic ("...") strings; accept either.
  const auto find_either = [](const std::string& t, const std::string& key, const std::string& value) {
    const std::string a = key + " = '" + value + "'", b = key + " = \"" + value + "\"";
    const auto at = t.find(a);
    return std::make_pair(at != std::string::npos ? at : t.find(b), a.size());
  };
  const auto [at, length] = find_either(text, "contact", "friction_pp");
  ASSERT_NE(at, std::string::npos) << text;
  text.replace(at, length, "contact = 'friction_pq'");
  try {
    parse_reduced_model_card(text, "c.toml");
    FAIL() << "expected InputError";
  } catch (const auger::InputError& e) {
    EXPECT_NE(e.fix().find("friction_pp"), std::string::npos) << e.fix();
  }
  // A term on something that is not a model parameter: the schema's choices suggest the nearest name.
  std::string bad_target = format_reduced_model_card(in);
  const auto [where, size] = find_either(bad_target, "parameter", "volumetric_efficiency");
  ASSERT_NE(where, std::string::npos);
  bad_target.replace(where, size, "parameter = 'volumetric_eficiency'");
  EXPECT_THROW(parse_reduced_model_card(bad_target, "c.toml"), auger::InputError);
}

// Cards of the older layout (no optional keys, no [options], no [provenance]) still read, with the defaults.
TEST(ModelCard, MinimalCardReadsWithDefaults) {
  const std::string text = R"([card]
kind = "reduced-model"
schema_version = 1
[geometry]
pitch_m = 0.1
shaft_diameter_m = 0.035
flight_diameter_m = 0.12
tube_diameter_m = 0.13
feed_length_m = 0.5
screw_length_m = 1.0
[parameters]
bulk_density_kg_m3 = 500.13
cells_per_pitch = 2
volumetric_efficiency = 0.9
fill_efficiency_slope = 0
max_fill = 1
intake_time_constant_s = 0.05
backflow_coefficient = 0
)";
  const ReducedModelCard card = parse_reduced_model_card(text, "minimal.toml");
  EXPECT_EQ(card.parameters.cells_per_pitch, 2);
  EXPECT_EQ(card.parameters.max_fill, 1.0);  // integer literal accepted for a real key
  EXPECT_EQ(card.parameters.reference_speed_rpm, 100.0);
  EXPECT_FALSE(card.parameters.centrifugal_roll_off.enabled);
  EXPECT_TRUE(card.contacts.empty());
  // A missing required key is named.
  std::string missing = text;
  missing.replace(missing.find("max_fill = 1\n"), 13, "");
  try {
    parse_reduced_model_card(missing, "minimal.toml");
    FAIL() << "expected InputError";
  } catch (const auger::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("max_fill"), std::string::npos) << e.what();
  }
}

// Every card shipped under models/reduced loads; the schema documents every key (unit column and meaning).
TEST(ModelCard, ShippedCardsLoadAndTheSchemaDocumentsTheKeys) {
  int n = 0;
  for (const auto& e : std::filesystem::directory_iterator(std::filesystem::path(AUGER_SOURCE_DIR) / "models/reduced"))
    if (e.path().extension() == ".toml") {
      EXPECT_NO_THROW(read_reduced_model_card(e.path())) << e.path();
      ++n;
    }
  EXPECT_GE(n, 1);
  const std::string md = auger::io::schema_reference_markdown(reduced_model_card_spec(), "Reduced-model card");
  for (const char* key : {"volumetric_efficiency", "intake_time_constant_s", "contact_term", "critical_froude", "truth_sha256"})
    EXPECT_NE(md.find(key), std::string::npos) << key;
}

TEST(ModelCard, SettableParameterNamesAreTheResolverNames) {
  auger::reduced::ReducedModelParameters p;
  for (const auto& name : settable_parameter_names()) EXPECT_NO_THROW(settable_parameter(p, name)) << name;
  settable_parameter(p, "centrifugal_roll_off.critical_froude") = 1.7;
  EXPECT_EQ(p.centrifugal_roll_off.critical_froude, 1.7);
  EXPECT_THROW(settable_parameter(p, "max_fil"), auger::InputError);
}

}  // namespace
