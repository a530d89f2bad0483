#include "wetdem/state/particles.hpp"

#include "wetdem/core/constants.hpp"

namespace wetdem {

void Particles::resize(std::size_t n) {
  id.resize(n);
  position.resize(n);
  velocity.resize(n);
  angular_velocity.resize(n);
  force.resize(n);
  torque.resize(n);
  radius.resize(n);
  inv_mass.resize(n);
  inv_inertia.resize(n);
  film_volume.resize(n);
  position_at_build.resize(n);
  image.resize(n);
  ruptures.resize(n);
  released_liquid.resize(n);
  species.resize(n);
  order_code.resize(n, order_last);
}

void Particles::add(std::uint32_t pid, const Vec3& x, const Vec3& v, const Vec3& w, double r,
                    double rho, double film, bool fixed, std::uint8_t of_species) {
  const double m = rho * 4.0 / 3.0 * pi * r * r * r;
  id.push_back(pid);
  position.push_back(x);
  velocity.push_back(fixed ? Vec3{} : v);
  angular_velocity.push_back(fixed ? Vec3{} : w);
  force.push_back({});
  torque.push_back({});
  radius.push_back(r);
  inv_mass.push_back(fixed ? 0.0 : 1.0 / m);
  inv_inertia.push_back(fixed ? 0.0 : 1.0 / (0.4 * m * r * r));
  film_volume.push_back(film);
  position_at_build.push_back(x);
  image.push_back({});
  ruptures.push_back(0);
  released_liquid.push_back(0.0);
  species.push_back(of_species);
  order_code.push_back(order_last);
}

namespace {
template <class T>
void apply(std::vector<T>& v, const std::vector<std::uint32_t>& order, std::vector<T>& tmp) {
  tmp.resize(order.size());  // (shorter than v: the particles left out are removed)
  for (std::size_t k = 0; k < order.size(); ++k) tmp[k] = v[order[k]];
  v.swap(tmp);
}
}  // namespace

void Particles::permute(const std::vector<std::uint32_t>& order) {
  std::vector<Vec3> tv;
  std::vector<double> td;
  std::vector<std::uint32_t> ti;
  apply(id, order, ti);
  apply(position, order, tv);
  apply(velocity, order, tv);
  apply(angular_velocity, order, tv);
  apply(force, order, tv);
  apply(torque, order, tv);
  apply(radius, order, td);
  apply(inv_mass, order, td);
  apply(inv_inertia, order, td);
  apply(film_volume, order, td);
  apply(position_at_build, order, tv);
  std::vector<Image> tim;
  apply(image, order, tim);
  apply(ruptures, order, ti);
  apply(released_liquid, order, td);
  std::vector<std::uint8_t> ts;
  apply(species, order, ts);
  std::vector<std::uint64_t> tc;
  apply(order_code, order, tc);
}

}  // namespace wetdem
