#include "mujoco_chain.hpp"

#include <mujoco/mujoco.h>

#include <cstring>
#include <sstream>
#include <stdexcept>

struct MujocoChain::Impl {
  std::string xml;
  mjModel* model = nullptr;
  mjData* data = nullptr;
  int n = 0;
};

namespace {

std::string chain_xml(const std::vector<double>& m, const std::vector<double>& L, double g) {
  std::ostringstream x;
  x.precision(17);
  x << "<mujoco model=\"pendulum_chain_" << m.size() << "\">\n"
    << "  <option gravity=\"0 " << -g << " 0\">\n"
    << "    <flag contact=\"disable\" constraint=\"disable\" frictionloss=\"disable\" limit=\"disable\"/>\n"
    << "  </option>\n  <worldbody>\n";
  std::string indent = "    ";
  for (size_t i = 0; i < m.size(); ++i) {
    const double inertia = m[i] * L[i] * L[i] / 12;  // about z; x and y do not enter a planar motion
    x << indent << "<body name=\"link" << i + 1 << "\" pos=\"0 " << (i == 0 ? 0.0 : -L[i - 1]) << " 0\">\n"
      << indent << "  <joint name=\"q" << i + 1 << "\" type=\"hinge\" axis=\"0 0 1\" pos=\"0 0 0\"/>\n"
      << indent << "  <inertial pos=\"0 " << -L[i] / 2 << " 0\" mass=\"" << m[i] << "\" diaginertia=\"" << inertia
      << " " << inertia << " " << inertia << "\"/>\n";
    indent += "  ";
  }
  for (size_t i = m.size(); i-- > 0;) {
    indent.resize(indent.size() - 2);
    x << indent << "</body>\n";
  }
  x << "  </worldbody>\n</mujoco>\n";
  return x.str();
}

}  // namespace

MujocoChain::MujocoChain(const std::vector<double>& m, const std::vector<double>& L, double g)
    : impl_(std::make_unique<Impl>()) {
  Impl& c = *impl_;
  c.n = static_cast<int>(m.size());
  c.xml = chain_xml(m, L, g);
  // Loaded from memory: a virtual file system with the one file.
  auto vfs = std::make_unique<mjVFS>();
  mj_defaultVFS(vfs.get());
  const char* name = "chain.xml";
  if (mj_makeEmptyFileVFS(vfs.get(), name, static_cast<int>(c.xml.size())) != 0)
    throw std::runtime_error("MuJoCo: cannot make the in-memory model file");
  const int index = mj_findFileVFS(vfs.get(), name);
  std::memcpy(vfs->filedata[index], c.xml.data(), c.xml.size());
  char error[1000] = "";
  c.model = mj_loadXML(name, vfs.get(), error, sizeof error);
  mj_deleteVFS(vfs.get());
  if (!c.model) throw std::runtime_error(std::string("MuJoCo: the chain does not load: ") + error);
  if (c.model->nv != c.n) throw std::runtime_error("MuJoCo: the chain has the wrong number of joints");
  c.data = mj_makeData(c.model);
}

MujocoChain::~MujocoChain() {
  if (impl_->data) mj_deleteData(impl_->data);
  if (impl_->model) mj_deleteModel(impl_->model);
}

const std::string& MujocoChain::xml() const { return impl_->xml; }

void MujocoChain::set_torques(const double* tau) {
  for (int i = 0; i < impl_->n; ++i) impl_->data->qfrc_applied[i] = tau[i];
}

void MujocoChain::accelerations(const double* q, const double* u, double* qacc) {
  Impl& c = *impl_;
  for (int i = 0; i < c.n; ++i) c.data->qpos[i] = q[i];
  for (int i = 0; i < c.n; ++i) c.data->qvel[i] = u[i];
  mj_forward(c.model, c.data);
  for (int i = 0; i < c.n; ++i) qacc[i] = c.data->qacc[i];
}
