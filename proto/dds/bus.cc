// The only translation unit that includes Fast DDS participant, writer and reader headers.
#include "proto/dds/bus.h"

#include <charconv>
#include <cstdlib>
#include <map>
#include <string>
#include <mutex>

#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/domain/DomainParticipantListener.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/DataWriterListener.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/DataReaderListener.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/topic/ContentFilteredTopic.hpp>
#include <fastdds/dds/topic/IContentFilter.hpp>
#include <fastdds/dds/topic/IContentFilterFactory.hpp>
#include <fastdds/dds/topic/TypeSupport.hpp>
#include <fastdds/rtps/transport/UDPv4TransportDescriptor.h>
#include <fastrtps/utils/IPLocator.h>

#include "proto/gen/VirepPubSubTypes.h"

namespace virep::proto {

namespace dds = eprosima::fastdds::dds;
using eprosima::fastrtps::Duration_t;
using eprosima::fastrtps::types::ReturnCode_t;

namespace {

// Participant lease (s): a dead peer is dropped in seconds, not the default 20 s.
constexpr int kParticipantLeaseS = 3;
// Haptic pose: deadline 5 ms, liveliness lease 90 ms asserted by each write
// (reliability-and-security.md §2.3: below ~5 ms a loaded 2-core host misses deadlines falsely;
// eight stations on two loaded cores stalled for 50 ms, so a dead station is declared at 90 ms,
// within the 100 ms the operator's safety needs).
constexpr std::uint32_t kPoseDeadlineNs = 5'000'000;
constexpr std::uint32_t kPoseLeaseNs = 90'000'000;
// Session readers a force or frame writer filters for (a server's --max-sessions is at most 256).
constexpr std::uint32_t kMaxFilteredReaders = 256;
// Archive replies kept for late-matching requesters (each at most 64 MiB).
constexpr int kArchiveRepliesKept = 4;
// The portless initial peer covers this many participants per host (dds-practice.md §1).
constexpr std::uint32_t kMaxParticipantsPerHost = 32;

dds::DomainParticipantQos LoopbackQos() {
  using eprosima::fastdds::rtps::UDPv4TransportDescriptor;
  using eprosima::fastrtps::rtps::IPLocator;
  using eprosima::fastrtps::rtps::Locator_t;
  // Built in code so no XML file or environment can change it. UDPv4 only: the Debian 2.9.1
  // build sends best-effort samples twice over SHM + UDP (dds-practice.md §3.1), and shared
  // memory segments outlive killed processes.
  dds::DomainParticipantQos pq;
  pq.transport().use_builtin_transports = false;
  auto udp = std::make_shared<UDPv4TransportDescriptor>();
  udp->interfaceWhiteList.emplace_back("127.0.0.1");
  udp->maxInitialPeersRange = kMaxParticipantsPerHost;
  pq.transport().user_transports.push_back(udp);
  Locator_t lo;
  IPLocator::setIPv4(lo, 127, 0, 0, 1);
  pq.wire_protocol().builtin.metatrafficUnicastLocatorList.push_back(lo);  // no multicast locator
  pq.wire_protocol().builtin.initialPeersList.push_back(lo);
  pq.wire_protocol().builtin.discovery_config.leaseDuration = Duration_t(kParticipantLeaseS, 0);
  pq.wire_protocol().builtin.discovery_config.leaseDuration_announcementperiod = Duration_t(1, 0);
  return pq;
}

// The session filter "session_id = %0" of a station's force and frame readers, on types whose
// first member is the key session_id (ForceFeedback, SceneFrame): the unsigned long right after
// the 4-byte encapsulation header, in the byte order the header names. Both ends register it:
// the server's writers evaluate it per station reader before they send (writer-side
// filtering), the readers once more on receipt. A custom class reads 4 bytes; the standard
// DDSSQL class would need TypeObjects on the wire (fastddsgen -typeobject).
constexpr char kSessionFilterClass[] = "VIREP_SESSION";
constexpr char kSessionFilterExpression[] = "session_id = %0";

class SessionFilter final : public dds::IContentFilter {
 public:
  explicit SessionFilter(std::uint32_t id) : id_(id) {}
  void Set(std::uint32_t id) { id_.store(id, std::memory_order_relaxed); }
  bool evaluate(const SerializedPayload& payload, const FilterSampleInfo&, const GUID_t&) const override {
    if (payload.data == nullptr || payload.length < 8) return false;
    const auto* b = payload.data;
    const bool little = (b[1] & 1) != 0;  // CDR_LE 0x0001, CDR_BE 0x0000
    const std::uint32_t v = little ? (b[4] | b[5] << 8 | b[6] << 16 | static_cast<std::uint32_t>(b[7]) << 24)
                                   : (static_cast<std::uint32_t>(b[4]) << 24 | b[5] << 16 | b[6] << 8 | b[7]);
    return v == id_.load(std::memory_order_relaxed);
  }

 private:
  std::atomic<std::uint32_t> id_;
};

class SessionFilterFactory final : public dds::IContentFilterFactory {
 public:
  ReturnCode_t create_content_filter(const char*, const char*, const dds::TopicDataType*, const char* expression,
                                     const ParameterSeq& parameters, dds::IContentFilter*& instance) override {
    // A null expression: new parameters for an existing instance.
    if (expression != nullptr && std::string(expression) != kSessionFilterExpression) {
      return ReturnCode_t::RETCODE_BAD_PARAMETER;
    }
    if (parameters.length() != 1 || parameters[0] == nullptr) return ReturnCode_t::RETCODE_BAD_PARAMETER;
    const std::string text = parameters[0];
    std::uint32_t id = 0;
    const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), id);
    if (ec != std::errc() || end != text.data() + text.size()) return ReturnCode_t::RETCODE_BAD_PARAMETER;
    if (instance == nullptr) {
      instance = new SessionFilter(id);
    } else {
      static_cast<SessionFilter*>(instance)->Set(id);
    }
    return ReturnCode_t::RETCODE_OK;
  }
  ReturnCode_t delete_content_filter(const char*, dds::IContentFilter* instance) override {
    delete static_cast<SessionFilter*>(instance);
    return ReturnCode_t::RETCODE_OK;
  }
};

SessionFilterFactory g_session_filters;  // outlives every participant

bool IsReliable(Topic t) {
  return t == Topic::kSessionRequest || t == Topic::kSessionReply || t == Topic::kArchiveRequest ||
         t == Topic::kArchiveReply;
}

template <typename Q>
void ApplyQos(Topic topic, Q* q) {
  q->data_sharing().off();
  q->durability().kind = dds::VOLATILE_DURABILITY_QOS;
  if (IsReliable(topic)) {
    q->reliability().kind = dds::RELIABLE_RELIABILITY_QOS;
    q->history().kind = dds::KEEP_LAST_HISTORY_QOS;
    q->history().depth = 32;
    if (topic == Topic::kSessionReply || topic == Topic::kArchiveReply) {
      // A requester's reader may be matched on its side before the server's writer has
      // matched it; a volatile reply sent in that window is lost. The last replies stay with
      // the writer and reach a reader that matches late (requesters pick theirs by client id
      // and correlation id). Archive replies can be large: fewer of them are kept.
      q->durability().kind = dds::TRANSIENT_LOCAL_DURABILITY_QOS;
      if (topic == Topic::kArchiveReply) q->history().depth = kArchiveRepliesKept;
    }
    return;
  }
  q->reliability().kind = dds::BEST_EFFORT_RELIABILITY_QOS;
  q->history().kind = dds::KEEP_LAST_HISTORY_QOS;  // per instance (session)
  q->history().depth = 1;
  if (topic == Topic::kHapticPose) {
    q->deadline().period = Duration_t(0, kPoseDeadlineNs);
    q->liveliness().kind = dds::MANUAL_BY_TOPIC_LIVELINESS_QOS;
    q->liveliness().lease_duration = Duration_t(0, kPoseLeaseNs);
  }
}

std::uint64_t HandleId(const dds::InstanceHandle_t& h) {
  std::uint64_t x = 1469598103934665603ull;  // FNV-1a over the 16 bytes of the GUID
  for (int i = 0; i < 16; ++i) x = (x ^ h.value[i]) * 1099511628211ull;
  return x;
}

template <typename T> struct TypeOf;
template <> struct TypeOf<msg::SessionRequest> { using Type = msg::SessionRequestPubSubType; };
template <> struct TypeOf<msg::SessionReply> { using Type = msg::SessionReplyPubSubType; };
template <> struct TypeOf<msg::HapticPose> { using Type = msg::HapticPosePubSubType; };
template <> struct TypeOf<msg::ForceFeedback> { using Type = msg::ForceFeedbackPubSubType; };
template <> struct TypeOf<msg::SceneFrame> { using Type = msg::SceneFramePubSubType; };
template <> struct TypeOf<msg::ArchiveRequest> { using Type = msg::ArchiveRequestPubSubType; };
template <> struct TypeOf<msg::ArchiveReply> { using Type = msg::ArchiveReplyPubSubType; };

}  // namespace

const char* WireName(Topic topic) {
  switch (topic) {
    case Topic::kSessionRequest: return "rq/virep/sessionRequest";
    case Topic::kSessionReply: return "rr/virep/sessionReply";
    case Topic::kHapticPose: return "rt/virep/haptic/pose";
    case Topic::kForceFeedback: return "rt/virep/haptic/force";
    case Topic::kSceneFrame: return "rt/virep/scene/frame";
    case Topic::kArchiveRequest: return "rq/virep/archiveRequest";
    case Topic::kArchiveReply: return "rr/virep/archiveReply";
  }
  return "?";
}

// Reports other participants of the domain (BusOptions::on_peer). With StatusMask::none() it
// takes no data callbacks from the readers (DATA_ON_READERS would preempt their listeners).
struct PeerListener final : dds::DomainParticipantListener {
  std::function<void(const std::string&, bool)> on_peer;
  void on_participant_discovery(dds::DomainParticipant*, eprosima::fastrtps::rtps::ParticipantDiscoveryInfo&& info) override {
    using Info = eprosima::fastrtps::rtps::ParticipantDiscoveryInfo;
    const bool present = info.status == Info::DISCOVERED_PARTICIPANT;
    const bool gone = info.status == Info::REMOVED_PARTICIPANT || info.status == Info::DROPPED_PARTICIPANT;
    if (on_peer && (present || gone)) on_peer(info.info.m_participantName.c_str(), present);
  }
};

struct Bus::Impl {
  std::unique_ptr<PeerListener> peers;  // outlives the participant (deleted in ~Impl's body)
  dds::DomainParticipant* participant{nullptr};
  double announcement_period{0}, lease{0};  // s
  dds::Publisher* publisher{nullptr};
  dds::Subscriber* subscriber{nullptr};
  std::mutex mu;  // topics
  std::map<Topic, dds::Topic*> topics;

  Result<dds::Topic*> TopicFor(Topic topic, dds::TypeSupport type) {
    std::lock_guard<std::mutex> lock(mu);
    if (auto it = topics.find(topic); it != topics.end()) return it->second;
    if (participant->find_type(type.get_type_name()).empty()) {
      if (type.register_type(participant) != ReturnCode_t::RETCODE_OK) {
        return Status::Internal(std::string("cannot register type ") + type.get_type_name());
      }
    }
    dds::Topic* t = participant->create_topic(WireName(topic), type.get_type_name(), dds::TOPIC_QOS_DEFAULT);
    if (!t) return Status::Internal(std::string("cannot create topic ") + WireName(topic));
    topics[topic] = t;
    return t;
  }
  ~Impl() {
    if (!participant) return;
    participant->delete_contained_entities();
    dds::DomainParticipantFactory::get_instance()->delete_participant(participant);
  }
};

template <typename T>
struct Writer<T>::Impl : dds::DataWriterListener {
  dds::Publisher* publisher{nullptr};
  dds::DataWriter* writer{nullptr};
  std::atomic<int> matched{0};
  void on_publication_matched(dds::DataWriter*, const dds::PublicationMatchedStatus& s) override {
    matched = s.current_count;
  }
  ~Impl() override {
    if (writer) publisher->delete_datawriter(writer);
  }
};

template <typename T>
struct Reader<T>::Impl : dds::DataReaderListener {
  dds::Subscriber* subscriber{nullptr};
  dds::DataReader* reader{nullptr};
  dds::DomainParticipant* participant{nullptr};
  dds::ContentFilteredTopic* filtered{nullptr};  // a session reader's topic
  ReaderCounters counters;
  std::mutex mu;  // callbacks
  std::function<void()> on_data;
  std::function<void(std::uint64_t)> on_lost;
  void on_data_available(dds::DataReader*) override {
    std::function<void()> cb;
    {
      std::lock_guard<std::mutex> lock(mu);
      cb = on_data;
    }
    if (cb) cb();
  }
  void on_subscription_matched(dds::DataReader*, const dds::SubscriptionMatchedStatus& s) override {
    counters.matched = s.current_count;
  }
  void on_requested_deadline_missed(dds::DataReader*, const dds::RequestedDeadlineMissedStatus&) override {
    ++counters.deadline_missed;
  }
  void on_liveliness_changed(dds::DataReader*, const dds::LivelinessChangedStatus& s) override {
    if (s.not_alive_count_change <= 0) return;
    ++counters.liveliness_lost;
    std::function<void(std::uint64_t)> cb;
    {
      std::lock_guard<std::mutex> lock(mu);
      cb = on_lost;
    }
    if (cb) cb(HandleId(s.last_publication_handle));
  }
  ~Impl() override {
    if (reader) {
      reader->set_listener(nullptr);
      subscriber->delete_datareader(reader);
    }
    if (filtered) participant->delete_contentfilteredtopic(filtered);
  }
};

template <typename T>
Writer<T>::Writer(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
template <typename T>
Writer<T>::~Writer() = default;
template <typename T>
bool Writer<T>::Write(const T& sample) {
  return impl_->writer->write(const_cast<T*>(&sample));
}
template <typename T>
int Writer<T>::matched() const {
  return impl_->matched.load();
}

template <typename T>
Reader<T>::Reader(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
template <typename T>
Reader<T>::~Reader() = default;
template <typename T>
bool Reader<T>::Take(T* sample, std::uint64_t* writer_id) {
  dds::SampleInfo info;
  while (impl_->reader->take_next_sample(sample, &info) == ReturnCode_t::RETCODE_OK) {
    if (!info.valid_data) continue;  // instance state changes
    ++impl_->counters.received;
    if (writer_id) *writer_id = HandleId(info.publication_handle);
    return true;
  }
  return false;
}
template <typename T>
void Reader<T>::OnData(std::function<void()> callback) {
  std::lock_guard<std::mutex> lock(impl_->mu);
  impl_->on_data = std::move(callback);
}
template <typename T>
void Reader<T>::OnLivelinessLost(std::function<void(std::uint64_t)> callback) {
  std::lock_guard<std::mutex> lock(impl_->mu);
  impl_->on_lost = std::move(callback);
}
template <typename T>
Status Reader<T>::SetSession(std::uint32_t id) {
  if (!impl_->filtered) return Status::InvalidArgument("not a session reader (Bus::MakeSessionReader)");
  if (impl_->filtered->set_expression_parameters({std::to_string(id)}) != ReturnCode_t::RETCODE_OK) {
    return Status::Internal("the session filter did not take session " + std::to_string(id));
  }
  return Status::Ok();
}
template <typename T>
const ReaderCounters& Reader<T>::counters() const {
  return impl_->counters;
}

Bus::Bus(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
Bus::~Bus() = default;
double Bus::announcement_period() const { return impl_->announcement_period; }
double Bus::lease() const { return impl_->lease; }

Result<std::unique_ptr<Bus>> Bus::Create(const BusOptions& options) {
  if (options.domain < 0 || options.domain > 232) return Status::InvalidArgument("DDS domain must be in [0, 232]");
  if (options.profile_file.empty()) {
    // The built-in loopback profile holds whatever the environment says: ROS_DISCOVERY_SERVER
    // would turn the participant into a discovery client even with QoS from code, and XML files
    // named by FASTRTPS_DEFAULT_PROFILES_FILE or in the working directory are not read
    // (dds-practice.md §1.1). Before the factory exists, so it never sees them.
    ::unsetenv("ROS_DISCOVERY_SERVER");
    ::unsetenv("FASTRTPS_DEFAULT_PROFILES_FILE");
    ::setenv("SKIP_DEFAULT_XML_FILE", "1", 1);
  }
  auto* factory = dds::DomainParticipantFactory::get_instance();
  dds::DomainParticipantQos pq;
  if (options.profile_file.empty()) {
    pq = LoopbackQos();
  } else {
    if (factory->load_XML_profiles_file(options.profile_file) != ReturnCode_t::RETCODE_OK) {
      return Status::InvalidArgument(options.profile_file + ": not a loadable Fast DDS XML profile file");
    }
    if (factory->get_participant_qos_from_profile("virep", pq) != ReturnCode_t::RETCODE_OK) {
      return Status::InvalidArgument(options.profile_file + ": has no participant profile named \"virep\"");
    }
  }
  pq.name(options.participant_name);
  auto impl = std::make_unique<Impl>();
  if (options.on_peer) {
    impl->peers = std::make_unique<PeerListener>();
    impl->peers->on_peer = options.on_peer;
  }
  impl->participant = factory->create_participant(options.domain, pq, impl->peers.get(), dds::StatusMask::none());
  const auto& discovery = pq.wire_protocol().builtin.discovery_config;
  impl->announcement_period = discovery.leaseDuration_announcementperiod.to_ns() * 1e-9;
  impl->lease = discovery.leaseDuration.to_ns() * 1e-9;
  if (!impl->participant) return Status::Unavailable("cannot create the DDS participant (transports?)");
  if (impl->participant->register_content_filter_factory(kSessionFilterClass, &g_session_filters) !=
      ReturnCode_t::RETCODE_OK) {
    return Status::Internal("cannot register the session filter");
  }
  impl->publisher = impl->participant->create_publisher(dds::PUBLISHER_QOS_DEFAULT);
  impl->subscriber = impl->participant->create_subscriber(dds::SUBSCRIBER_QOS_DEFAULT);
  if (!impl->publisher || !impl->subscriber) return Status::Internal("cannot create the DDS publisher/subscriber");
  return std::unique_ptr<Bus>(new Bus(std::move(impl)));
}

template <typename T>
Result<std::unique_ptr<Writer<T>>> Bus::MakeWriter(Topic topic) {
  Result<dds::Topic*> t = impl_->TopicFor(topic, dds::TypeSupport(new typename TypeOf<T>::Type()));
  if (!t.ok()) return t.status();
  dds::DataWriterQos q = dds::DATAWRITER_QOS_DEFAULT;
  ApplyQos(topic, &q);
  if (topic == Topic::kForceFeedback || topic == Topic::kSceneFrame) {
    // Filter for every station's session reader (the default filters for 32 at most and
    // sends the rest everything).
    q.writer_resource_limits().reader_filters_allocation =
        eprosima::fastrtps::ResourceLimitedContainerConfig(0u, kMaxFilteredReaders, 1u);
  }
  auto w = std::make_unique<typename Writer<T>::Impl>();
  w->publisher = impl_->publisher;
  w->writer = impl_->publisher->create_datawriter(*t, q, w.get(), dds::StatusMask::all());
  if (!w->writer) return Status::Internal(std::string("cannot create a writer on ") + WireName(topic));
  return std::make_unique<Writer<T>>(std::move(w));
}

template <typename T>
Result<std::unique_ptr<Reader<T>>> Bus::MakeReader(Topic topic) {
  Result<dds::Topic*> t = impl_->TopicFor(topic, dds::TypeSupport(new typename TypeOf<T>::Type()));
  if (!t.ok()) return t.status();
  dds::DataReaderQos q = dds::DATAREADER_QOS_DEFAULT;
  ApplyQos(topic, &q);
  auto r = std::make_unique<typename Reader<T>::Impl>();
  r->subscriber = impl_->subscriber;
  r->reader = impl_->subscriber->create_datareader(*t, q, r.get(), dds::StatusMask::all());
  if (!r->reader) return Status::Internal(std::string("cannot create a reader on ") + WireName(topic));
  return std::make_unique<Reader<T>>(std::move(r));
}

template <typename T>
Result<std::unique_ptr<Reader<T>>> Bus::MakeSessionReader(Topic topic) {
  if (topic != Topic::kForceFeedback && topic != Topic::kSceneFrame) {
    return Status::InvalidArgument(std::string(WireName(topic)) + " is not a session's stream");
  }
  Result<dds::Topic*> t = impl_->TopicFor(topic, dds::TypeSupport(new typename TypeOf<T>::Type()));
  if (!t.ok()) return t.status();
  static std::atomic<int> serial{0};  // a content filtered topic's name is unique per participant
  const std::string name = std::string(WireName(topic)) + "/session-filter-" + std::to_string(++serial);
  dds::ContentFilteredTopic* filtered = impl_->participant->create_contentfilteredtopic(
      name, *t, kSessionFilterExpression, {"0"}, kSessionFilterClass);
  if (!filtered) return Status::Internal("cannot create the session filter on " + std::string(WireName(topic)));
  dds::DataReaderQos q = dds::DATAREADER_QOS_DEFAULT;
  ApplyQos(topic, &q);
  auto r = std::make_unique<typename Reader<T>::Impl>();
  r->subscriber = impl_->subscriber;
  r->participant = impl_->participant;
  r->filtered = filtered;
  r->reader = impl_->subscriber->create_datareader(filtered, q, r.get(), dds::StatusMask::all());
  if (!r->reader) return Status::Internal(std::string("cannot create a session reader on ") + WireName(topic));
  return std::make_unique<Reader<T>>(std::move(r));
}

#define VIREP_BUS_TYPE(T)                                                         \
  template class Writer<T>;                                                       \
  template class Reader<T>;                                                       \
  template Result<std::unique_ptr<Writer<T>>> Bus::MakeWriter<T>(Topic topic);   \
  template Result<std::unique_ptr<Reader<T>>> Bus::MakeReader<T>(Topic topic);   \
  template Result<std::unique_ptr<Reader<T>>> Bus::MakeSessionReader<T>(Topic topic);
VIREP_BUS_TYPE(msg::SessionRequest)
VIREP_BUS_TYPE(msg::SessionReply)
VIREP_BUS_TYPE(msg::HapticPose)
VIREP_BUS_TYPE(msg::ForceFeedback)
VIREP_BUS_TYPE(msg::SceneFrame)
VIREP_BUS_TYPE(msg::ArchiveRequest)
VIREP_BUS_TYPE(msg::ArchiveReply)
#undef VIREP_BUS_TYPE

}  // namespace virep::proto
