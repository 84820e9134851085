#pragma once
// Model card of the reduced model: its parameters, where they came from, and (for calibrated cards) how the
// parameters depend on the DEM contact parameters, as a small TOML file (models/reduced/*.toml) validated against
// a typed schema (auger::io::schema; reference page docs/config-reference.md).
#include <filesystem>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "auger/io/schema.hpp"
#include "auger/reduced/compartment_model.hpp"

namespace auger::calib {

struct ModelCardProvenance {
  std::string source;  ///< e.g. "hand-set to the reference study's 0.805 kg/s at 100 r/min", or a DEM campaign id
  std::string method;  ///< e.g. "calibrate_reduced_model on campaign X, closures ..."
  std::string date;    ///< ISO 8601
  std::string notes;
  // Calibrated cards: what produced them (empty for hand-set cards).
  std::string truth_table;      ///< path of the DEM truth table the card was fitted on
  std::string truth_sha256;     ///< its SHA-256
  std::string code_version;     ///< auger version of the DEM runs
  std::string code_commit;      ///< git commit of the DEM runs
  std::string dem_cases;        ///< DEM case cards and their SHA-256, "case.toml=HASH, ..."
  std::string fitted_runs;      ///< run ids used in the fit
  std::string held_out_runs;    ///< run ids held out, with the prediction error on them
};

/// A DEM contact parameter the card's parameters depend on (a closure input, settable with `--set NAME=VALUE`).
struct ContactInput {
  std::string name;        ///< e.g. "friction_pp" (a DEM run-record column)
  double reference = 0.0;  ///< x_ref: the card's [parameters] hold the values at x = x_ref
  double scale = 1.0;      ///< x_scale: the closure is linear in (x - x_ref) / x_scale
  std::string unit;
};

/// theta = theta_card + coefficient * ((x - x_ref) / x_scale)^power for one parameter and one contact input
/// (power 1: the affine term; power 2: a square term, the curvature of a closure fitted over a wide range; power 3:
/// a cube term). A term on efficiency_speed_slope makes the speed slope depend on the contact point (a speed x
/// contact interaction of the volumetric efficiency).
struct ContactTerm {
  std::string parameter;  ///< a settable parameter name (see settable_parameter_names), e.g. "volumetric_efficiency"
  std::string contact;    ///< a ContactInput name
  double coefficient = 0.0;
  int power = 1;          ///< 1, 2 or 3
  std::string contact2{};  ///< non-empty: an interaction term coefficient * u * u2 of two contacts (power 1)
};

/// The fit's uncertainty, for prediction intervals: the covariance of the fitted closure coefficients (in the fit's
/// order: per closure its base value, its speed slope when it has one, then its terms in [[contact_term]] order) and
/// the residual standard deviation of a DEM run about the fitted model. Empty for hand-set cards.
struct CardUncertainty {
  std::vector<std::string> coefficients;  ///< e.g. "volumetric_efficiency.base", ".speed", ".friction_pw^2"
  std::vector<double> covariance;         ///< row-major, coefficients.size()^2, in the coefficients' units
  double residual_sd_kg_s = 0.0;          ///< sd of a DEM run's steady flow about the model (fit residual)
  int degrees_of_freedom = 0;             ///< of the fit
  bool empty() const { return coefficients.empty(); }
};

struct ReducedModelCard {
  std::string name;
  reduced::ReducedModelParameters parameters;  ///< at the contact reference point
  ModelCardProvenance provenance;
  std::vector<ContactInput> contacts;
  std::vector<ContactTerm> contact_terms;
  CardUncertainty uncertainty;
};

/// The card's values of its uncertainty's coefficients, in that order: the base value of each closure's parameter,
/// the efficiency's speed slope, the [[contact_term]] coefficients. Throws InputError when the names do not match
/// the card's closures.
std::vector<double*> uncertainty_coefficients(ReducedModelCard& card);

/// The card schema ([card], [provenance], [geometry], [parameters], [options.*], [[contact]], [[contact_term]]).
const io::TableSpec& reduced_model_card_spec();

/// TOML text of a card.
std::string format_reduced_model_card(const ReducedModelCard& card);
/// Parses a card. Unknown or missing keys, wrong types and invalid values throw InputError naming the key
/// (with a "did you mean" for misspelt keys). `source_name` is used in messages.
ReducedModelCard parse_reduced_model_card(std::string_view text, const std::string& source_name);

/// File versions. Throw IoError when the file cannot be written/read.
void write_reduced_model_card(const ReducedModelCard& card, const std::filesystem::path& path);
ReducedModelCard read_reduced_model_card(const std::filesystem::path& path);

/// Names of the scalar model parameters `--set` and contact terms may address (the [parameters] keys, the geometry
/// lengths and the option values as "option.key", e.g. "centrifugal_roll_off.strength").
std::vector<std::string> settable_parameter_names();
/// The parameter called `name` (see settable_parameter_names); InputError with a suggestion when unknown.
double& settable_parameter(reduced::ReducedModelParameters& parameters, const std::string& name);

/// The card's parameters at the given settings: each NAME=VALUE is either a contact input (evaluated through the
/// card's contact terms; unset contacts stay at their reference) or a model parameter (set directly, after the
/// contact terms). Throws InputError for unknown names (with a suggestion) and invalid resulting parameters.
reduced::ReducedModelParameters resolve_card_parameters(const ReducedModelCard& card,
                                                        const std::vector<std::pair<std::string, double>>& settings);

}  // namespace auger::calib
