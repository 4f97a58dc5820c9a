// The Ledger on physics fingerprints, results reused across sweeps, panels
// and body-search lineage (db/ledger.h).
#include <spdlog/spdlog.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include "db/gene_blob.h"
#include "db/ledger.h"
#include "db/ledger_impl.h"

namespace ercs {

using namespace ledger_detail;

Status Ledger::SetJobKeys(const std::vector<std::pair<int64_t, std::string>>& keys) {
  return impl_->Transaction("store " + std::to_string(keys.size()) + " job keys", [&]() -> Status {
    for (const auto& entry : keys) {
      Status u = impl_->Run("UPDATE jobs SET job_key = ? WHERE id = ?",
                            [&](Binder& b) { b.Bind(1, std::string_view(entry.second)).Bind(2, entry.first); });
      if (!u.ok()) return u;
    }
    return OkStatus();
  });
}

StatusOr<std::vector<std::pair<std::string, int64_t>>> Ledger::KeyedResults(int64_t sweep_id) {
  std::vector<std::pair<std::string, int64_t>> out;
  Status s = impl_->Read("count keyed results", [&] {
    return impl_->Query(
        "SELECT s.name, COUNT(*) FROM jobs j JOIN sweeps s ON s.id = j.sweep_id "
        "WHERE j.sweep_id <> ? AND j.state = 2 AND j.job_key <> '' GROUP BY s.id ORDER BY s.name",
        [&](Binder& b) { b.Bind(1, sweep_id); },
        [&](const Binder& r) { out.emplace_back(r.Text(0), r.Int(1)); });
  });
  if (!s.ok()) return s;
  return out;
}

StatusOr<std::optional<ReusableResult>> Ledger::FindReusableResult(std::string_view key, int64_t sweep_id,
                                                                   int64_t physics_id) {
  std::optional<ReusableResult> out;
  Status s = impl_->Read("find a reusable result", [&] {
    return impl_->Query(
        "SELECT v.job_id, v.fitness, v.valid, v.energy, v.steps, v.wall_s, v.worker, v.attempt, v.invalid_reason, "
        "v.physics_id, j.sweep_id, s.name FROM jobs j JOIN evaluations v ON v.job_id = j.id "
        "JOIN sweeps s ON s.id = j.sweep_id "
        "WHERE j.job_key = ? AND j.sweep_id <> ? AND j.state = 2 AND v.physics_id = ? "
        "AND NOT EXISTS (SELECT 1 FROM quarantined_workers q WHERE q.sweep_id = j.sweep_id AND q.worker = v.worker) "
        "ORDER BY j.id LIMIT 1",
        [&](Binder& b) { b.Bind(1, key).Bind(2, sweep_id).Bind(3, physics_id); },
        [&](const Binder& r) {
          ReusableResult found;
          found.result = EvaluationFromRow(r);
          found.result.physics_id = r.Int(9);
          found.sweep_id = r.Int(10);
          found.sweep = r.Text(11);
          out = std::move(found);
        });
  });
  if (!s.ok()) return s;
  return out;
}


Status Ledger::RecordBodies(int64_t sweep_id, const std::vector<BodyRecord>& bodies) {
  return impl_->Transaction("record the bodies of sweep " + std::to_string(sweep_id), [&]() -> Status {
    for (const BodyRecord& b : bodies) {
      Status s = impl_->Run(
          "INSERT OR REPLACE INTO bodies (sweep_id, search, generation, idx, body, parent_a, parent_b, operators, "
          "fitness, text) VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?, ?)",
          [&](Binder& bind) {
            bind.Bind(1, sweep_id)
                .Bind(2, std::string_view(b.search))
                .Bind(3, b.generation)
                .Bind(4, b.index)
                .Bind(5, std::string_view(b.body))
                .Bind(6, b.parent_a)
                .Bind(7, b.parent_b)
                .Bind(8, std::string_view(b.operators));
            if (b.fitness) {
              bind.Bind(9, *b.fitness);
            } else {
              bind.BindNull(9);
            }
            bind.Bind(10, std::string_view(b.text));
          });
      if (!s.ok()) return s;
    }
    return OkStatus();
  });
}

StatusOr<std::vector<BodyRecord>> Ledger::Bodies(std::string_view search) {
  std::vector<BodyRecord> out;
  Status s = impl_->Read("read bodies", [&] {
    return impl_->Query(
        "SELECT b.search, b.generation, b.idx, b.body, b.parent_a, b.parent_b, b.operators, b.fitness, s.name, "
        "b.text "
        "FROM bodies b JOIN sweeps s ON s.id = b.sweep_id WHERE ?1 = '' OR b.search = ?1 "
        "ORDER BY b.search, b.generation, b.idx",
        [&](Binder& b) { b.Bind(1, search); },
        [&](const Binder& r) {
          BodyRecord b;
          b.search = r.Text(0);
          b.generation = static_cast<int>(r.Int(1));
          b.index = static_cast<int>(r.Int(2));
          b.body = r.Text(3);
          b.parent_a = static_cast<int>(r.Int(4));
          b.parent_b = static_cast<int>(r.Int(5));
          b.operators = r.Text(6);
          if (!r.IsNull(7)) b.fitness = r.Real(7);
          b.sweep = r.Text(8);
          b.text = r.Text(9);
          out.push_back(std::move(b));
        });
  });
  if (!s.ok()) return s;
  return out;
}

StatusOr<int64_t> Ledger::PhysicsId(std::string_view fingerprint) {
  int64_t id = 0;
  Status s = impl_->Transaction("record a physics fingerprint", [&]() -> Status {
    Status q = impl_->Run("INSERT OR IGNORE INTO physics (fingerprint) VALUES (?)",
                          [&](Binder& b) { b.Bind(1, fingerprint); });
    if (!q.ok()) return q;
    return impl_->Query("SELECT id FROM physics WHERE fingerprint = ?", [&](Binder& b) { b.Bind(1, fingerprint); },
                        [&](const Binder& r) { id = r.Int(0); });
  });
  if (!s.ok()) return s;
  return id;
}

StatusOr<std::optional<std::string>> Ledger::SweepPhysics(int64_t sweep_id) {
  std::optional<std::string> out;
  Status s = impl_->Read("read the physics of sweep " + std::to_string(sweep_id), [&] {
    return impl_->Query("SELECT p.fingerprint FROM sweeps s JOIN physics p ON p.id = s.physics_id WHERE s.id = ?",
                        [&](Binder& b) { b.Bind(1, sweep_id); }, [&](const Binder& r) { out = r.Text(0); });
  });
  if (!s.ok()) return s;
  return out;
}

Status Ledger::SetSweepPhysics(int64_t sweep_id, int64_t physics_id) {
  return impl_->Transaction("set the physics of sweep " + std::to_string(sweep_id), [&]() -> Status {
    return impl_->Run("UPDATE sweeps SET physics_id = ? WHERE id = ?",
                      [&](Binder& b) { b.Bind(1, physics_id).Bind(2, sweep_id); });
  });
}

Status Ledger::MarkMixedPhysics(int64_t sweep_id) {
  return impl_->Transaction("mark sweep " + std::to_string(sweep_id) + " mixed physics", [&]() -> Status {
    return impl_->Run("UPDATE sweeps SET mixed_physics = 1 WHERE id = ?", [&](Binder& b) { b.Bind(1, sweep_id); });
  });
}

namespace {
constexpr const char* kPanelColumns = "id, sweep_id, seed, scenarios, tasks, perturbation, finished";
PanelRecord ReadPanel(const Binder& r) {
  PanelRecord p;
  p.id = r.Int(0);
  p.sweep_id = r.Int(1);
  p.seed = static_cast<uint64_t>(r.Int(2));
  p.scenarios = static_cast<int>(r.Int(3));
  p.tasks = r.Text(4);
  p.perturbation = r.Text(5);
  p.finished = r.Int(6) != 0;
  return p;
}
}  // namespace

StatusOr<std::vector<PanelRecord>> Ledger::Panels(int64_t sweep_id) {
  std::vector<PanelRecord> out;
  Status s = impl_->Read("read panels of sweep " + std::to_string(sweep_id), [&] {
    return impl_->Query(std::string("SELECT ") + kPanelColumns + " FROM panels WHERE sweep_id = ? ORDER BY id",
                        [&](Binder& b) { b.Bind(1, sweep_id); },
                        [&](const Binder& r) { out.push_back(ReadPanel(r)); });
  });
  if (!s.ok()) return s;
  return out;
}

StatusOr<PanelRecord> Ledger::FindOrCreatePanel(int64_t sweep_id, uint64_t seed, int scenarios,
                                                std::string_view tasks, std::string_view perturbation) {
  std::optional<PanelRecord> found;
  Status s = impl_->Transaction("find or create panel", [&]() -> Status {
    auto find = [&] {
      return impl_->Query(std::string("SELECT ") + kPanelColumns +
                              " FROM panels WHERE sweep_id = ? AND seed = ? AND scenarios = ? AND tasks = ? "
                              "AND perturbation = ?",
                          [&](Binder& b) {
                            b.Bind(1, sweep_id).Bind(2, static_cast<int64_t>(seed)).Bind(3, scenarios);
                            b.Bind(4, tasks).Bind(5, perturbation);
                          },
                          [&](const Binder& r) { found = ReadPanel(r); });
    };
    if (Status f = find(); !f.ok() || found) return f;
    Status i = impl_->Run(
        "INSERT INTO panels (sweep_id, seed, scenarios, tasks, perturbation, created_at) VALUES (?, ?, ?, ?, ?, ?)",
        [&](Binder& b) {
          b.Bind(1, sweep_id).Bind(2, static_cast<int64_t>(seed)).Bind(3, scenarios).Bind(4, tasks);
          b.Bind(5, perturbation).Bind(6, std::string_view(NowUtc()));
        });
    if (!i.ok()) return i;
    return find();
  });
  if (!s.ok()) return s;
  if (!found) return Status::Internal("panel not found after creating it");
  return *found;
}

StatusOr<int64_t> Ledger::EnsureJob(int64_t sweep_id, int experiment, const std::vector<double>& genes,
                                    const JobSlot& slot) {
  int64_t id = 0;
  Status s = impl_->Transaction("ensure job of experiment " + std::to_string(experiment), [&]() -> Status {
    StatusOr<int64_t> job = impl_->JobForGenes(Impl::GenerationKey{sweep_id, experiment, 0}, genes, slot);
    if (!job.ok()) return job.status();
    id = *job;
    return OkStatus();
  });
  if (!s.ok()) return s;
  return id;
}

Status Ledger::MarkPanelFinished(int64_t panel_id) {
  return impl_->Transaction("mark panel finished", [&]() -> Status {
    return impl_->Run("UPDATE panels SET finished = 1 WHERE id = ?", [&](Binder& b) { b.Bind(1, panel_id); });
  });
}

}  // namespace ercs
