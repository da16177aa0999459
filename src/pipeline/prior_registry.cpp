// SPDX-License-Identifier: GPL-3.0-or-later
// The table of orientation priors, and the Prior handle that names one.
#include <sml/priors/prior_registry.h>

#include "pipeline/builtin_priors.h"

#include <deque>
#include <iterator>
#include <mutex>
#include <stdexcept>

namespace sml {

namespace {

/// Entries live in a deque: pointers to them stay valid as entries are added.
struct Registry
{
  std::mutex mutex;
  std::deque<Prior_entry> entries;

  Registry()
  {
#define SML_REGISTER_BUILTIN_PRIOR(NAME) entries.push_back(internal::NAME##_prior_entry());
    SML_BUILTIN_PRIORS(SML_REGISTER_BUILTIN_PRIOR)
#undef SML_REGISTER_BUILTIN_PRIOR
  }
};

Registry& registry()
{
  static Registry r;
  return r;
}

std::string registered_names()
{
  std::string s;
  for (const Prior_entry* e : registered_priors()) s += (s.empty() ? "" : ", ") + e->name;
  return s;
}

} // namespace

Scene_frame prior_frame(const Prior_input& in)
{
  if (in.frame) return *in.frame;
  const Eigen::Vector3d up = has_normal_direction(in.options.up) ? in.options.up : Eigen::Vector3d::UnitZ();
  return scene_frame(in.geometry.normals, in.geometry.centroids, in.geometry.areas, up);
}

std::vector<const Prior_entry*> registered_priors()
{
  Registry& r = registry();
  std::lock_guard<std::mutex> lock(r.mutex);
  std::vector<const Prior_entry*> out;
  for (const Prior_entry& e : r.entries) out.push_back(&e);
  return out;
}

const Prior_entry* find_prior(const std::string& name)
{
  Registry& r = registry();
  std::lock_guard<std::mutex> lock(r.mutex);
  for (const Prior_entry& e : r.entries)
    if (e.name == name) return &e;
  return nullptr;
}

void register_prior(Prior_entry entry)
{
  if (entry.name.empty()) throw std::invalid_argument("register_prior: a prior needs a name");
  if (!entry.costs && entry.name != "none")
    throw std::invalid_argument("register_prior: prior '" + entry.name + "' has no cost function");
  Registry& r = registry();
  std::lock_guard<std::mutex> lock(r.mutex);
  for (const Prior_entry& e : r.entries)
    if (e.name == entry.name) throw std::invalid_argument("register_prior: a prior named '" + entry.name + "' exists");
  r.entries.push_back(std::move(entry));
}

namespace {
/// The names of Prior_kind, in its order.
constexpr const char* builtin_prior_names[] = {"local", "none", "gravity", "global", "robust"};
} // namespace

const char* prior_name(Prior_kind prior) { return builtin_prior_names[static_cast<int>(prior)]; }

bool parse_prior(const std::string& name, Prior_kind& prior)
{
  for (int k = 0; k < int(std::size(builtin_prior_names)); ++k)
    if (name == builtin_prior_names[k]) {
      prior = static_cast<Prior_kind>(k);
      return true;
    }
  return false;
}

Prior::Prior() : m_name("local") {}
Prior::Prior(Prior_kind kind) : m_name(prior_name(kind)) {}
Prior::Prior(std::string name) : m_name(std::move(name)) {}
Prior::Prior(const char* name) : m_name(name) {}
Prior::Prior(std::shared_ptr<const Prior_entry> entry) : m_name(entry ? entry->name : ""), m_custom(std::move(entry))
{
  if (!m_custom) throw std::invalid_argument("Prior: null entry");
}

const Prior_entry& Prior::entry() const
{
  if (m_custom) return *m_custom;
  if (const Prior_entry* e = find_prior(m_name)) return *e;
  throw std::invalid_argument("unknown prior '" + m_name + "'; registered priors: " + registered_names());
}

Energy_weights default_energy_weights(Prior_kind prior) { return Prior(prior).entry().default_weights; }
Energy_weights default_energy_weights(const Prior& prior) { return prior.entry().default_weights; }

Prior custom_prior(std::string name, std::vector<float> costs, Energy_weights weights)
{
  auto table = std::make_shared<const std::vector<float>>(std::move(costs));
  return custom_prior(
    std::move(name),
    [table](const Prior_input& in) {
      if (table->size() != in.num_faces() * std::size_t(in.num_classes()))
        throw std::invalid_argument("custom prior: " + std::to_string(table->size()) + " costs, expected faces x classes = " +
                                    std::to_string(in.num_faces() * std::size_t(in.num_classes())));
      return *table;
    },
    false, weights);
}

Prior custom_prior(std::string name, std::function<std::vector<float>(const Prior_input&)> costs, bool needs_coarse,
                   Energy_weights weights)
{
  if (!costs) throw std::invalid_argument("custom_prior: no cost function");
  auto e = std::make_shared<Prior_entry>();
  e->name = std::move(name);
  e->description = "a prior of the caller's own";
  e->default_weights = weights;
  e->needs_coarse = [needs_coarse](const Labeling_options&) { return needs_coarse; };
  e->costs = [costs = std::move(costs)](const Prior_input& in, Labeling_report&) { return costs(in); };
  return Prior(std::shared_ptr<const Prior_entry>(std::move(e)));
}

} // namespace sml
