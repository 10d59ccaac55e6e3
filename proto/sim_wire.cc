#include "proto/sim_wire.h"

#include <algorithm>
#include <cstdio>

namespace virep::proto {

void ForceToWire(std::uint32_t session, const PoseIn& used, std::int64_t tick, const dlo::StepOutput& out,
                 double stiffness, const Eigen::Vector3d& stiffness_axis, bool recording, msg::ForceFeedback* m) {
  m->session_id(session);
  m->seq_echo(used.seq);
  m->pose_stamp_ns(used.stamp_ns);
  m->tick(tick);
  m->force({out.device.force.x(), out.device.force.y(), out.device.force.z()});
  m->torque({out.device.torque.x(), out.device.torque.y(), out.device.torque.z()});
  m->stiffness(stiffness);
  m->stiffness_axis({stiffness_axis.x(), stiffness_axis.y(), stiffness_axis.z()});
  std::uint32_t flags = recording ? kRecording : 0u;
  if (out.input_rejected) flags |= kInputRejected;
  if (out.recovered) flags |= kSolverRecovered;
  if (out.force_clamped) flags |= kForceClamped;
  m->flags(flags);
}

void FrameToWire(std::uint32_t session, std::int64_t tick, double t, const dlo::DloState& dlo,
                 const contact::ContactState& state, const geometry::Pose& X_WD,
                 const Eigen::Vector3d& force, bool recording, msg::SceneFrame* m) {
  m->session_id(session);
  m->tick(tick);
  m->t(t);
  auto& nodes = m->nodes();
  nodes.clear();
  for (const auto& p : dlo.p_WN) nodes.insert(nodes.end(), {p.x(), p.y(), p.z()});
  m->gripper_position({dlo.X_WG.translation().x(), dlo.X_WG.translation().y(), dlo.X_WG.translation().z()});
  m->gripper_orientation(geometry::QuaternionWxyz(dlo.X_WG));
  m->device_position({X_WD.translation().x(), X_WD.translation().y(), X_WD.translation().z()});
  m->force({force.x(), force.y(), force.z()});
  auto& contacts = m->contacts();
  contacts.resize(std::min<size_t>(state.contacts.size(), 64));
  for (size_t i = 0; i < contacts.size(); ++i) {
    const auto& c = state.contacts[i];
    contacts[i].point({c.p_WY.x(), c.p_WY.y(), c.p_WY.z()});
    contacts[i].normal({c.n_W.x(), c.n_W.y(), c.n_W.z()});
    char label[16];
    std::snprintf(label, sizeof(label), "%s,%d", contact::ClassName(c.cls), c.object_id);
    contacts[i].label(label);
  }
  char text[512];
  contact::FormatState(state, text, sizeof(text));
  m->state(text);
  m->recording(recording);
}

}  // namespace virep::proto
