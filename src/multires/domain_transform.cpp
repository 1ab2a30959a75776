#include "deformable_gf/multires/domain_transform.h"

#include <algorithm>
#include <limits>
#include <map>
#include <stdexcept>
#include <unordered_map>

namespace deformable_gf {
namespace {

uint64_t edge_key(int a, int b) {
  if (a > b) std::swap(a, b);
  return (static_cast<uint64_t>(a) << 32) | static_cast<uint32_t>(b);
}

// Opposite vertices of every edge of one level's faces.
std::unordered_map<uint64_t, std::vector<int>> opposite_vertices(const Eigen::Matrix3Xi& faces) {
  std::unordered_map<uint64_t, std::vector<int>> opp;
  opp.reserve(3 * faces.cols());
  for (Eigen::Index f = 0; f < faces.cols(); ++f)
    for (int e = 0; e < 3; ++e) opp[edge_key(faces(e, f), faces((e + 1) % 3, f))].push_back(faces((e + 2) % 3, f));
  return opp;
}

// The other vertex opposite edge (a, b) than `not_this`, or -1.
int across(const std::unordered_map<uint64_t, std::vector<int>>& opp, int a, int b, int not_this) {
  auto it = opp.find(edge_key(a, b));
  if (it == opp.end()) return -1;
  for (int v : it->second)
    if (v != not_this) return v;
  return -1;
}

}  // namespace

std::string wavelet_name(const WaveletOptions& o) {
  return std::string(o.lifted ? "lifted " : "unlifted ") + (o.basis == WaveletBasis::Linear ? "linear" : "butterfly");
}

WaveletBasis parse_wavelet_basis(const std::string& name) {
  if (name == "linear") return WaveletBasis::Linear;
  if (name == "butterfly") return WaveletBasis::Butterfly;
  throw std::invalid_argument("unknown wavelet basis '" + name + "' (expected linear or butterfly)");
}

DomainTransform::DomainTransform(const SubdivisionHierarchy& h, std::vector<int> vertices,
                                 const Eigen::VectorXd& areas, const WaveletOptions& options)
    : vertices_(std::move(vertices)), options_(options) {
  const int n = h.mesh.num_vertices(), L = h.levels();
  if (static_cast<int>(h.vertex_level.size()) != n || static_cast<int>(h.parent_edge.size()) != n)
    throw std::invalid_argument("DomainTransform: the subdivision hierarchy is incomplete");
  if (areas.size() != n)
    throw std::invalid_argument("DomainTransform: " + std::to_string(areas.size()) + " nodal areas for " +
                                std::to_string(n) + " vertices");
  std::sort(vertices_.begin(), vertices_.end());
  std::vector<int> pos_of(n, -1);
  for (size_t p = 0; p < vertices_.size(); ++p) {
    const int v = vertices_[p];
    if (v < 0 || v >= n)
      throw std::invalid_argument("DomainTransform: vertex id " + std::to_string(v) + " outside [0, " +
                                  std::to_string(n) + ")");
    if (p > 0 && vertices_[p - 1] == v)
      throw std::invalid_argument("DomainTransform: vertex " + std::to_string(v) + " listed twice");
    pos_of[v] = static_cast<int>(p);
  }
  const int s = size();
  level_.resize(s);
  level_end_.assign(L + 1, 0);
  for (int p = 0; p < s; ++p) {
    level_[p] = h.vertex_level[vertices_[p]];
    for (int l = level_[p]; l <= L; ++l) level_end_[l] = p + 1;
  }
  for (int l = 1; l <= L; ++l) level_end_[l] = std::max(level_end_[l], level_end_[l - 1]);

  // Prediction stencils ~s (3.25, Figs. 3.2-3.3) with the boundary rules of 3.1.5.
  std::vector<std::vector<StencilEntry>> pred(s), lift(s);
  for (int j = 0; j < L; ++j) {
    const auto opp = options_.basis == WaveletBasis::Butterfly
                         ? opposite_vertices(h.level_faces[j])
                         : std::unordered_map<uint64_t, std::vector<int>>();
    for (int p = level_end_[j]; p < level_end_[j + 1]; ++p) {
      const int m = vertices_[p];
      const int v1 = h.parent_edge[m][0], v2 = h.parent_edge[m][1];
      std::map<int, double> st;  // position -> weight (repeated stencil vertices add up)
      bool butterfly = false;
      if (options_.basis == WaveletBasis::Butterfly) {
        const int f1 = across(opp, v1, v2, -1);
        const int f2 = across(opp, v1, v2, f1);
        const int e[4] = {f1 >= 0 ? across(opp, v1, f1, v2) : -1, f1 >= 0 ? across(opp, v2, f1, v1) : -1,
                          f2 >= 0 ? across(opp, v1, f2, v2) : -1, f2 >= 0 ? across(opp, v2, f2, v1) : -1};
        const int all[8] = {v1, v2, f1, f2, e[0], e[1], e[2], e[3]};
        butterfly = std::all_of(all, all + 8, [&](int v) { return v >= 0 && pos_of[v] >= 0; });
        if (butterfly) {  // [DLG90] with tension w = 1/16
          st[pos_of[v1]] += 0.5;
          st[pos_of[v2]] += 0.5;
          st[pos_of[f1]] += 0.125;
          st[pos_of[f2]] += 0.125;
          for (int k = 0; k < 4; ++k) st[pos_of[e[k]]] -= 1.0 / 16;
        }
      }
      const int a1 = pos_of[v1], a2 = pos_of[v2];
      if (!butterfly) {
        if (a1 >= 0 && a2 >= 0) {
          st[a1] = 0.5;
          st[a2] = 0.5;
        } else if (a1 >= 0 || a2 >= 0) {
          st[std::max(a1, a2)] = 1.0;  // constant estimate from the one aunt
        } else if (level_end_[j] > 0) {  // nearest domain vertex of the aunts' level
          int best = 0;
          double bd = std::numeric_limits<double>::infinity();
          for (int q = 0; q < level_end_[j]; ++q) {
            const double d = (h.mesh.vertices.col(vertices_[q]) - h.mesh.vertices.col(m)).squaredNorm();
            if (d < bd) bd = d, best = q;
          }
          st[best] = 1.0;
        }
      }
      for (const auto& [q, w] : st)
        if (w != 0) pred[p].push_back({q, w});
      if (options_.lifted) {  // aunts in the domain: filled with s below
        if (a1 >= 0) lift[p].push_back({a1, 0});
        if (a2 >= 0) lift[p].push_back({a2, 0});
      }
    }
  }
  // Scaling-function integrals I_{j,k} (3.32, 3.34) from I_{L,l} = a_l, coarse level by
  // level, and the lifting coefficients s_{j,k,m} = I_{j+1,m} / (2 I_{j,k}) (3.33), or
  // I_{j+1,m} / I_{j,v1} with one aunt (3.39).
  integrals_.resize(s);
  for (int p = 0; p < s; ++p) integrals_(p) = areas(vertices_[p]);
  for (int j = L - 1; j >= 0; --j) {
    for (int p = level_end_[j]; p < level_end_[j + 1]; ++p)
      for (const StencilEntry& e : pred[p]) integrals_(e.pos) += e.w * integrals_(p);
    for (int p = level_end_[j]; p < level_end_[j + 1]; ++p) {
      auto& lp = lift[p];
      lp.erase(std::remove_if(lp.begin(), lp.end(), [&](const StencilEntry& e) { return !(integrals_(e.pos) > 0); }),
               lp.end());
      for (StencilEntry& e : lp) e.w = integrals_(p) / (static_cast<double>(lp.size()) * integrals_(e.pos));
    }
  }
  auto flatten = [&](const std::vector<std::vector<StencilEntry>>& in, std::vector<int>& ptr,
                     std::vector<StencilEntry>& out) {
    ptr.assign(s + 1, 0);
    for (int p = 0; p < s; ++p) ptr[p + 1] = ptr[p] + static_cast<int>(in[p].size());
    out.clear();
    for (const auto& v : in) out.insert(out.end(), v.begin(), v.end());
  };
  flatten(pred, pred_ptr_, pred_);
  flatten(lift, lift_ptr_, lift_);
  // Reverse lifting lists per level, for selective reconstruction.
  rl_off_.assign(L + 1, 0);
  for (int j = 0; j < L; ++j) rl_off_[j + 1] = rl_off_[j] + level_end_[j];
  std::vector<std::vector<StencilEntry>> rl(rl_off_[L]);
  for (int j = 0; j < L; ++j)
    for (int p = level_end_[j]; p < level_end_[j + 1]; ++p)
      for (const StencilEntry& e : lift[p]) rl[rl_off_[j] + e.pos].push_back({p, e.w});
  rlift_ptr_.assign(rl.size() + 1, 0);
  for (size_t i = 0; i < rl.size(); ++i) rlift_ptr_[i + 1] = rlift_ptr_[i] + static_cast<int>(rl[i].size());
  rlift_.clear();
  for (const auto& v : rl) rlift_.insert(rlift_.end(), v.begin(), v.end());
}

void DomainTransform::forward(double* x) const {
  for (int j = levels() - 1; j >= 0; --j) {
    const int b = level_end_[j], e = level_end_[j + 1];
    for (int p = b; p < e; ++p) {  // AnalysisI (3.27): detail = value - prediction
      double* xp = x + 3 * p;
      for (int i = pred_ptr_[p]; i < pred_ptr_[p + 1]; ++i) {
        const double* xk = x + 3 * pred_[i].pos;
        const double w = pred_[i].w;
        xp[0] -= w * xk[0], xp[1] -= w * xk[1], xp[2] -= w * xk[2];
      }
    }
    for (int p = b; p < e; ++p) {  // AnalysisII (3.35): lift the aunts
      const double* xp = x + 3 * p;
      for (int i = lift_ptr_[p]; i < lift_ptr_[p + 1]; ++i) {
        double* xk = x + 3 * lift_[i].pos;
        const double w = lift_[i].w;
        xk[0] += w * xp[0], xk[1] += w * xp[1], xk[2] += w * xp[2];
      }
    }
  }
}

void DomainTransform::inverse(double* x, int to_level) const {
  if (to_level < 0 || to_level > levels())
    throw std::invalid_argument("reconstruction level " + std::to_string(to_level) + " outside [0, " +
                                std::to_string(levels()) + "] (the model's finest level is " +
                                std::to_string(levels()) + ")");
  for (int j = 0; j < to_level; ++j) {
    const int b = level_end_[j], e = level_end_[j + 1];
    for (int p = b; p < e; ++p) {  // SynthesisI (3.36)
      const double* xp = x + 3 * p;
      for (int i = lift_ptr_[p]; i < lift_ptr_[p + 1]; ++i) {
        double* xk = x + 3 * lift_[i].pos;
        const double w = lift_[i].w;
        xk[0] -= w * xp[0], xk[1] -= w * xp[1], xk[2] -= w * xp[2];
      }
    }
    for (int p = b; p < e; ++p) {  // SynthesisII (3.29)
      double* xp = x + 3 * p;
      for (int i = pred_ptr_[p]; i < pred_ptr_[p + 1]; ++i) {
        const double* xk = x + 3 * pred_[i].pos;
        const double w = pred_[i].w;
        xp[0] += w * xk[0], xp[1] += w * xk[1], xp[2] += w * xk[2];
      }
    }
  }
}

void DomainTransform::forward(Eigen::Ref<Eigen::MatrixXd> X) const {
  if (X.rows() != 3 * size())
    throw std::invalid_argument("wavelet transform: " + std::to_string(X.rows()) + " rows for a domain of " +
                                std::to_string(size()) + " vertices");
  for (Eigen::Index c = 0; c < X.cols(); ++c) forward(X.col(c).data());
}

void DomainTransform::inverse(Eigen::Ref<Eigen::MatrixXd> X, int to_level) const {
  if (X.rows() != 3 * size())
    throw std::invalid_argument("wavelet transform: " + std::to_string(X.rows()) + " rows for a domain of " +
                                std::to_string(size()) + " vertices");
  for (Eigen::Index c = 0; c < X.cols(); ++c) inverse(X.col(c).data(), to_level);
}

std::vector<std::vector<int>> split_domains(const SubdivisionHierarchy& h, const std::vector<int>& vertices) {
  const int n = h.mesh.num_vertices();
  std::vector<int> in(n, 0), parent(n);
  for (int v : vertices) {
    if (v < 0 || v >= n) throw std::invalid_argument("split_domains: vertex id " + std::to_string(v) + " out of range");
    in[v] = 1;
  }
  for (int v = 0; v < n; ++v) parent[v] = v;
  auto find = [&](int v) {
    while (parent[v] != v) v = parent[v] = parent[parent[v]];
    return v;
  };
  const Eigen::Matrix3Xi& F = h.mesh.faces;
  for (Eigen::Index f = 0; f < F.cols(); ++f)
    for (int e = 0; e < 3; ++e) {
      const int a = F(e, f), b = F((e + 1) % 3, f);
      if (in[a] && in[b]) parent[find(a)] = find(b);
    }
  std::map<int, std::vector<int>> comp;  // root -> members
  std::vector<int> sorted = vertices;
  std::sort(sorted.begin(), sorted.end());
  for (int v : sorted) comp[find(v)].push_back(v);
  std::vector<std::vector<int>> out;
  for (auto& [r, vs] : comp) out.push_back(std::move(vs));
  std::sort(out.begin(), out.end(), [](const auto& a, const auto& b) { return a.front() < b.front(); });
  return out;
}

}  // namespace deformable_gf
