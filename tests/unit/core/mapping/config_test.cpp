// Every threshold of fusion, object models and dense clouds is a config field with help, a unit
// where it has one, and a range that holds its default.
#include <gtest/gtest.h>

#include <set>
#include <string>

#include "core/mapping/dense_cloud.h"
#include "core/mapping/fusion.h"
#include "core/mapping/object_model.h"

namespace vantage::mapping {
namespace {

struct Collect {
  std::string prefix;
  std::vector<std::string> keys;
  std::string helps;
  std::vector<std::string> problems;

  template <class T>
  void field(const char* key, T& value, const char* help, cfg::Range r = {}, const char* = "") {
    keys.push_back(prefix + key);
    helps += std::string(help) + "\n";
    if (std::string(help).empty()) problems.push_back(prefix + key + ": no help");
    if constexpr (std::is_arithmetic_v<T> && !std::is_same_v<T, bool>) {
      const double v = static_cast<double>(value);
      if (v < r.min || v > r.max) problems.push_back(prefix + key + ": default out of range");
    }
  }
  void field(const char* key, std::string&, const char* help, const cfg::Choices& = {}) {
    keys.push_back(prefix + key);
    helps += std::string(help) + "\n";
  }
  template <class S>
  void section(const char* key, S& sub) {
    const std::string saved = prefix;
    prefix += std::string(key) + ".";
    sub.visit(*this);
    prefix = saved;
  }
};

template <class C>
Collect collect() {
  C c;
  Collect v;
  c.visit(v);
  EXPECT_EQ(c.validate(), "");
  return v;
}

TEST(MappingConfig, FusionFieldsHaveHelpAndValidDefaults) {
  const Collect v = collect<FusionConfig>();
  EXPECT_TRUE(v.problems.empty()) << v.problems.front();
  const std::set<std::string> keys(v.keys.begin(), v.keys.end());
  for (const char* k : {"time_tolerance_ms", "ground_height_m", "dbscan.eps_m", "dbscan.min_points",
                        "labels", "max_range_m"}) {
    EXPECT_TRUE(keys.count(k)) << k;
  }
}

TEST(MappingConfig, ObjectModelThresholdsCarryThePapersNames) {
  const Collect v = collect<ObjectModelConfig>();
  EXPECT_TRUE(v.problems.empty()) << v.problems.front();
  for (const char* name : {"T_iou", "T_score", "T_p", "p_inc", "p_dec", "T_IOM", "T_doc"}) {
    EXPECT_NE(v.helps.find(name), std::string::npos) << name;
  }
  EXPECT_EQ(v.keys.size(), 23u);
}

TEST(MappingConfig, DenseCloudFieldsHaveHelpAndValidDefaults) {
  const Collect v = collect<DenseCloudConfig>();
  EXPECT_TRUE(v.problems.empty()) << v.problems.front();
  DenseCloudConfig bad;
  bad.min_range_m = 9;
  EXPECT_NE(bad.validate(), "");
  ObjectModelConfig bad_model;
  bad_model.p_min = 0.9;
  bad_model.p_max = 0.8;
  EXPECT_NE(bad_model.validate(), "");
}

}  // namespace
}  // namespace vantage::mapping
