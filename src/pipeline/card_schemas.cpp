#include "auger/pipeline/card_schemas.hpp"

#include <sstream>

#include "auger/calib/model_card.hpp"
#include "auger/pipeline/campaign.hpp"
#include "auger/pipeline/dem_case.hpp"
#include "auger/pipeline/study.hpp"

namespace auger::pipeline {

std::vector<CardSchema> card_schemas() {
  return {
      {"Study card", "models/studies/*/study.toml", &study_card_spec()},
      {"Campaign card", "models/campaigns/*.toml", &campaign_card_spec()},
      {"DEM case card", "models/cases/*.toml", &dem_case_card_spec()},
      {"Material card", "models/materials/*.toml", &material_card_spec()},
      {"Geometry card", "models/geometries/*.toml", &geometry_card_spec()},
      {"Reduced-model card", "models/reduced/*.toml", &calib::reduced_model_card_spec()},
  };
}

std::string config_reference_markdown() {
  std::ostringstream md;
  md << "# Card reference\n\n"
     << "Generated from the schemas in the code by `auger docs config`; do not edit by hand (a test compares this "
        "page with the generated text). Cards are TOML files. Every key has a type, a unit, a default (or is "
        "required) and an allowed range; an unknown key is an error that suggests the nearest known key.\n\n";
  for (const auto& c : card_schemas()) md << schema_reference_markdown(*c.spec, c.title + " (`" + c.location + "`)") << "\n";
  return md.str();
}

}  // namespace auger::pipeline
