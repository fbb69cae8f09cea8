#include "scene/scene.h"

namespace sheer {

void Triangles::clear() {
  for (auto* v : {&p0, &p1, &p2, &n0, &n1, &n2}) v->clear();
  material.clear();
}

void Triangles::reserve(size_t n) {
  for (auto* v : {&p0, &p1, &p2, &n0, &n1, &n2}) v->reserve(n);
  material.reserve(n);
}

void Triangles::push_back(Vec3 a, Vec3 b, Vec3 c, Vec3 na, Vec3 nb, Vec3 nc, uint32_t mat) {
  p0.push_back(a);
  p1.push_back(b);
  p2.push_back(c);
  n0.push_back(na);
  n1.push_back(nb);
  n2.push_back(nc);
  material.push_back(mat);
}

void Triangles::append(const Triangles& o) {
  p0.insert(p0.end(), o.p0.begin(), o.p0.end());
  p1.insert(p1.end(), o.p1.begin(), o.p1.end());
  p2.insert(p2.end(), o.p2.begin(), o.p2.end());
  n0.insert(n0.end(), o.n0.begin(), o.n0.end());
  n1.insert(n1.end(), o.n1.begin(), o.n1.end());
  n2.insert(n2.end(), o.n2.begin(), o.n2.end());
  material.insert(material.end(), o.material.begin(), o.material.end());
}

uint32_t Scene::MaterialIndex(const std::string& name) {
  for (size_t i = 0; i < material_names.size(); ++i)
    if (material_names[i] == name) return uint32_t(i);
  materials.push_back(Material{});
  material_names.push_back(name);
  return uint32_t(materials.size() - 1);
}

Aabb Scene::Bounds() const {
  Aabb b;
  for (size_t i = 0; i < triangles.size(); ++i) {
    b.Grow(triangles.p0[i]);
    b.Grow(triangles.p1[i]);
    b.Grow(triangles.p2[i]);
  }
  return b;
}

}  // namespace sheer
