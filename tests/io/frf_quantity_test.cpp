// Tests of the FRF shape a file states (frf_quantity.hpp): names, units, UFF58 headers, and the
// FRF tables that carry them (to_frf_record).
#include "sdofid/io/frf_quantity.hpp"

#include <gtest/gtest.h>

#include <optional>
#include <string>
#include <vector>

#include "sdofid/io/frf.hpp"
#include "sdofid/io/uff.hpp"

namespace sdofid {
namespace {

std::optional<FrfModel> model_of(std::string_view header) {
  const auto s = frf_shape_from_header(header);
  return s ? std::optional<FrfModel>(s->model) : std::nullopt;
}

TEST(FrfQuantity, UnitsOfEachQuantity) {
  EXPECT_EQ(quantity_from_unit("m"), PhysicalQuantity::kDisplacement);
  EXPECT_EQ(quantity_from_unit(" \xc2\xb5m "), PhysicalQuantity::kDisplacement);  // micro sign
  EXPECT_EQ(quantity_from_unit("mm/s"), PhysicalQuantity::kVelocity);
  EXPECT_EQ(quantity_from_unit("(in/s)"), PhysicalQuantity::kVelocity);
  EXPECT_EQ(quantity_from_unit("m/s^2"), PhysicalQuantity::kAcceleration);
  EXPECT_EQ(quantity_from_unit("m/s\xc2\xb2"), PhysicalQuantity::kAcceleration);  // superscript two
  EXPECT_EQ(quantity_from_unit("m/s2"), PhysicalQuantity::kAcceleration);
  EXPECT_EQ(quantity_from_unit("m s^-2"), PhysicalQuantity::kAcceleration);
  EXPECT_EQ(quantity_from_unit("G"), PhysicalQuantity::kAcceleration);
  EXPECT_EQ(quantity_from_unit("N"), PhysicalQuantity::kForce);
  EXPECT_EQ(quantity_from_unit("lbf"), PhysicalQuantity::kForce);
  EXPECT_FALSE(quantity_from_unit("Hz"));
  EXPECT_FALSE(quantity_from_unit("deg"));
  EXPECT_FALSE(quantity_from_unit(""));
}

TEST(FrfQuantity, ShapeFromNames) {
  EXPECT_EQ(model_of("accelerance_re"), FrfModel::kAccelerance);
  EXPECT_EQ(model_of("Inertance (dB)"), FrfModel::kAccelerance);
  EXPECT_EQ(model_of("Mobility_Im"), FrfModel::kMobility);
  EXPECT_EQ(model_of("Transmissibility_phase_deg"), FrfModel::kTransmissibility);
  EXPECT_EQ(model_of("receptance"), FrfModel::kReceptance);
  EXPECT_EQ(model_of("compliance_mag"), FrfModel::kReceptance);
}

TEST(FrfQuantity, ShapeFromUnits) {
  EXPECT_EQ(model_of("|H| [(m/s^2)/N]"), FrfModel::kAccelerance);
  EXPECT_EQ(model_of("|H| (m/N)"), FrfModel::kReceptance);
  EXPECT_EQ(model_of("H_re [mm/s/N]"), FrfModel::kMobility);
  EXPECT_EQ(model_of("H1 [g/N]"), FrfModel::kAccelerance);
  EXPECT_EQ(model_of("mag [dB re 1 (m/s^2)/N]"), FrfModel::kAccelerance);
  EXPECT_EQ(model_of("T [g/g]"), FrfModel::kTransmissibility);
  EXPECT_EQ(model_of("T [(m/s^2)/(m/s^2)]"), FrfModel::kTransmissibility);
  EXPECT_EQ(model_of("m/N"), FrfModel::kReceptance);
  const auto s = frf_shape_from_header("|H| [(m/s^2)/N]");
  ASSERT_TRUE(s);
  EXPECT_EQ(s->evidence, "unit '(m/s^2)/N'");
}

TEST(FrfQuantity, NamesThatSayNothing) {
  for (const char* h : {"H1_re", "Re(H11)", "magnitude", "phase [deg]", "|H| [dB]", "H_mag",
                        "coherence", "N/m", "m/s", "g", "phase (rad)", "amplitude [V]"})
    EXPECT_FALSE(model_of(h)) << h;
}

TEST(FrfQuantity, DisagreeingHeadersStateNothing) {
  const std::vector<std::string> agree{"H_re [m/N]", "H_im [m/N]"};
  const std::vector<std::string> disagree{"H_re [m/N]", "H_im [(m/s)/N]"};
  EXPECT_EQ(frf_shape_from_headers(agree)->model, FrfModel::kReceptance);
  EXPECT_FALSE(frf_shape_from_headers(disagree));
}

TEST(FrfQuantity, UffHeader) {
  UffFunction f;
  f.ordinate.spec_data_type = kUffSpecAcceleration;
  f.denominator.spec_data_type = kUffSpecExcitationForce;
  EXPECT_EQ(frf_shape_from_uff(f)->model, FrfModel::kAccelerance);
  f.ordinate.spec_data_type = kUffSpecVelocity;
  EXPECT_EQ(frf_shape_from_uff(f)->model, FrfModel::kMobility);
  f.ordinate.spec_data_type = kUffSpecDisplacement;
  EXPECT_EQ(frf_shape_from_uff(f)->model, FrfModel::kReceptance);
  f.denominator.spec_data_type = kUffSpecDisplacement;
  EXPECT_EQ(frf_shape_from_uff(f)->model, FrfModel::kTransmissibility);
  // Unknown data types: the units labels decide.
  f.ordinate = UffAxis{};
  f.denominator = UffAxis{};
  EXPECT_FALSE(frf_shape_from_uff(f));
  f.ordinate.units_label = "m/s^2";
  f.denominator.units_label = "N";
  EXPECT_EQ(frf_shape_from_uff(f)->model, FrfModel::kAccelerance);
  f.denominator.units_label = "NONE";
  f.ordinate.units_label = "(m/s)/N";
  EXPECT_EQ(frf_shape_from_uff(f)->model, FrfModel::kMobility);
  f.ordinate.units_label = "NONE";
  f.function_type = kUffTransmissibility;
  EXPECT_EQ(frf_shape_from_uff(f)->model, FrfModel::kTransmissibility);
}

FrfRecord table_record(std::string_view text, std::string_view spec = {}) {
  auto table = parse_csv(text, "t.csv");
  EXPECT_TRUE(table.has_value());
  if (!table) return {};
  auto rec = to_frf_record(*table, spec);
  EXPECT_TRUE(rec.has_value()) << (rec ? "" : rec.error().to_string());
  return rec ? *rec : FrfRecord{};
}

TEST(FrfQuantity, TableRecordsCarryTheStatedShape) {
  // Magnitude with its unit in brackets beside an unnamed phase: one FRF (it was read as two).
  const FrfRecord a = table_record("f [Hz],|H| [(m/s^2)/N],phase [deg]\n1,2,90\n2,3,-90\n");
  EXPECT_EQ(a.name, "H");
  EXPECT_TRUE(a.has_phase);
  EXPECT_NEAR(a.response[0].imag(), 2.0, 1e-12);
  EXPECT_EQ(a.stated_model, FrfModel::kAccelerance);
  EXPECT_EQ(a.stated_by, ModelSource::kNames);
  const FrfRecord b = table_record("freq,Mobility_Re,Mobility_Im\n1,1,0\n2,2,0\n");
  EXPECT_EQ(b.stated_model, FrfModel::kMobility);
  const FrfRecord c = table_record("freq_hz,H1_re,H1_im\n1,1,0\n2,2,0\n");
  EXPECT_FALSE(c.stated_model);
  // Two FRFs, each its own statement.
  const std::string two = "freq_hz,A_re [m/N],A_im [m/N],B_re [g/N],B_im [g/N]\n1,1,0,1,0\n2,2,0,2,0\n";
  EXPECT_EQ(table_record(two, "A").stated_model, FrfModel::kReceptance);
  EXPECT_EQ(table_record(two, "B").stated_model, FrfModel::kAccelerance);
}

TEST(FrfQuantity, UnnamedPartsStillMakeTheirOwnFrf) {
  // "real,imag" alone: the unnamed FRF "H"; after a complete named FRF, a new one.
  auto table = parse_csv("f,H1_re,H1_im,real,imag\n1,1,0,1,0\n2,2,0,2,0\n", "t.csv");
  ASSERT_TRUE(table);
  const auto list = list_frf_columns(*table);
  ASSERT_TRUE(list);
  EXPECT_EQ(list->size(), 2u);
}

}  // namespace
}  // namespace sdofid
