// The benchmark's live peer in C++ on OpenRTM-aist (1.2 or 2.x): the same component as
// bench/peer.py (RMRC and the RH unit on all four ports of RH_HandCtrlWrapper), for the
// figures users see with C++ peers.
//
// Every cycle of its own EC it writes ThPos (n+1: n joint angles, then the width) and
// JointVel (n) with a sequence number in the first joints (three decimal digits per
// joint, digit / 1000, least significant first: the scheme of bench/peer.py) and records
// when each was sent. It records every Th and JointGripVel sample when it arrives (an
// ON_RECEIVED data listener, called in the ORB thread that received it), with the
// component's time stamp and the sequence number carried back.
//
// On SIGTERM or SIGINT it writes its recordings to --out and exits. The file
// (bench/cxxpeer.py reads it): the 8 bytes "RHBPEER1", then per array a 32-byte
// NUL-padded name, an int64 count and count int64 values, all little-endian.
//
//     bench-peer-cxx --out FILE [--jointnum 6] [--width 0.035] -f rtc.conf [OpenRTM options]
//
// Built by bench/cxx/build.sh against an OpenRTM-aist C++ installation.
// The data types first: OpenRTM's port templates look up their Any operators where
// they are defined, so those must be declared before the port headers.
#include <rtm/idl/BasicDataTypeSkel.h>

#include <rtm/ConnectorListener.h>
#include <rtm/DataFlowComponentBase.h>
#include <rtm/DataInPort.h>
#include <rtm/DataOutPort.h>
#include <rtm/Manager.h>

#include "standalone_component.h"

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <mutex>
#include <string>
#include <vector>

namespace
{
const int DIGITS = 3;       // joints that carry the sequence number
const int64_t BASE = 1000;  // values per joint: digit / BASE

int g_jointnum = 6;
double g_width = 0.035;

const standalone::Spec peer_spec{"BenchPeer", "benchmark peer of RH_HandCtrlWrapper (C++)",
                                 "bench"};

int64_t clock_ns(clockid_t clock)
{
  timespec ts{};
  clock_gettime(clock, &ts);
  return static_cast<int64_t>(ts.tv_sec) * 1000000000 + ts.tv_nsec;
}

void encode(int64_t seq, RTC::TimedDoubleSeq& value, int digits)
{
  for (int i = 0; i < digits; ++i)
    {
      value.data[i] = static_cast<double>(seq % BASE) / BASE;
      seq /= BASE;
    }
}

// Samples that arrived on one InPort: seq, arrival (monotonic and wall ns), stamp (ns).
struct Recording
{
  std::mutex lock;
  std::vector<int64_t> seq, mono, wall, stamp;
  int64_t bad{0};
  int digits{DIGITS};

  void add(const RTC::TimedDoubleSeq& data)
  {
    int64_t mono_ns = clock_ns(CLOCK_MONOTONIC), wall_ns = clock_ns(CLOCK_REALTIME);
    std::lock_guard<std::mutex> guard(lock);
    if (static_cast<int>(data.data.length()) < digits)
      {
        ++bad;
        return;
      }
    int64_t value = 0, scale = 1;
    for (int i = 0; i < digits; ++i)
      {
        double x = data.data[i] * BASE;
        if (!std::isfinite(x))
          {
            ++bad;
            return;
          }
        value += std::llround(x) * scale;
        scale *= BASE;
      }
    seq.push_back(value);
    mono.push_back(mono_ns);
    wall.push_back(wall_ns);
    stamp.push_back(static_cast<int64_t>(data.tm.sec) * 1000000000 + data.tm.nsec);
  }
};

class OnReceived : public RTC::ConnectorDataListenerT<RTC::TimedDoubleSeq>
{
public:
  explicit OnReceived(Recording& recording) : m_recording(recording) {}
  RTC::ConnectorListenerStatus::Enum operator()(RTC::ConnectorInfo& /*info*/,
                                                RTC::TimedDoubleSeq& data) override
  {
    m_recording.add(data);
    return RTC::ConnectorListenerStatus::NO_CHANGE;
  }

private:
  Recording& m_recording;
};

void write_array(FILE* out, const char* name, const std::vector<int64_t>& values, size_t count)
{
  char padded[32] = {0};
  std::strncpy(padded, name, sizeof(padded) - 1);
  int64_t n = static_cast<int64_t>(count);
  std::fwrite(padded, 1, sizeof(padded), out);
  std::fwrite(&n, sizeof(n), 1, out);
  if (count)
    {
      std::fwrite(values.data(), sizeof(int64_t), count, out);
    }
}
}  // namespace

class BenchPeer : public RTC::DataFlowComponentBase
{
public:
  explicit BenchPeer(RTC::Manager* manager)
    : RTC::DataFlowComponentBase(manager),
      m_thpos_out("ThPos", m_thpos), m_jointvel_out("JointVel", m_jointvel),
      m_th_in("Th", m_th), m_jgv_in("JointGripVel", m_jgv)
  {
    m_digits = g_jointnum < DIGITS ? g_jointnum : DIGITS;
    m_th_rec.digits = m_jgv_rec.digits = m_digits;
    m_thpos.data.length(g_jointnum + 1);
    m_jointvel.data.length(g_jointnum);
    for (int i = 0; i < g_jointnum; ++i)
      {
        m_thpos.data[i] = 0.0;
        m_jointvel.data[i] = 0.0;
      }
    m_thpos.data[g_jointnum] = g_width;
    const size_t reserve = 1 << 16;
    m_sent_seq.reserve(reserve);
    m_sent_mono.reserve(reserve);
    m_sent_wall.reserve(reserve);
  }

  RTC::ReturnCode_t onInitialize() override
  {
    addOutPort("ThPos", m_thpos_out);
    addOutPort("JointVel", m_jointvel_out);
    addInPort("Th", m_th_in);
    addInPort("JointGripVel", m_jgv_in);
    m_th_in.addConnectorDataListener(RTC::ConnectorDataListenerType::ON_RECEIVED,
                                     new OnReceived(m_th_rec));
    m_jgv_in.addConnectorDataListener(RTC::ConnectorDataListenerType::ON_RECEIVED,
                                      new OnReceived(m_jgv_rec));
    return RTC::RTC_OK;
  }

  RTC::ReturnCode_t onExecute(RTC::UniqueId /*ec_id*/) override
  {
    int64_t seq = ++m_seq;
    encode(seq, m_thpos, m_digits);
    encode(seq, m_jointvel, m_digits);
    int64_t wall = clock_ns(CLOCK_REALTIME);
    {
      std::lock_guard<std::mutex> guard(m_sent_lock);
      m_sent_seq.push_back(seq);
      m_sent_mono.push_back(clock_ns(CLOCK_MONOTONIC));
      m_sent_wall.push_back(wall);
    }
    m_thpos.tm.sec = static_cast<CORBA::ULong>(wall / 1000000000);
    m_thpos.tm.nsec = static_cast<CORBA::ULong>(wall % 1000000000);
    m_jointvel.tm = m_thpos.tm;
    m_thpos_out.write();
    m_jointvel_out.write();
    return RTC::RTC_OK;
  }

  // The recordings, in the names bench/peer.py gives them.
  bool save(const char* path)
  {
    std::string tmp = std::string(path) + ".tmp";
    FILE* out = std::fopen(tmp.c_str(), "wb");
    if (out == nullptr)
      {
        std::perror(tmp.c_str());
        return false;
      }
    std::fwrite("RHBPEER1", 1, 8, out);
    {
      std::lock_guard<std::mutex> guard(m_sent_lock);
      size_t n = m_sent_wall.size();
      write_array(out, "sent_seq", m_sent_seq, n);
      write_array(out, "sent_mono", m_sent_mono, n);
      write_array(out, "sent_wall", m_sent_wall, n);
    }
    save_recording(out, "th", m_th_rec);
    save_recording(out, "jgv", m_jgv_rec);
    std::vector<int64_t> bad{m_th_rec.bad, m_jgv_rec.bad};
    write_array(out, "bad", bad, bad.size());
    bool ok = std::fclose(out) == 0;
    return ok && std::rename(tmp.c_str(), path) == 0;
  }

private:
  static void save_recording(FILE* out, const std::string& prefix, Recording& rec)
  {
    std::lock_guard<std::mutex> guard(rec.lock);
    size_t n = rec.stamp.size();
    write_array(out, (prefix + "_seq").c_str(), rec.seq, n);
    write_array(out, (prefix + "_mono").c_str(), rec.mono, n);
    write_array(out, (prefix + "_wall").c_str(), rec.wall, n);
    write_array(out, (prefix + "_stamp").c_str(), rec.stamp, n);
  }

  RTC::TimedDoubleSeq m_thpos, m_jointvel, m_th, m_jgv;
  RTC::OutPort<RTC::TimedDoubleSeq> m_thpos_out, m_jointvel_out;
  RTC::InPort<RTC::TimedDoubleSeq> m_th_in, m_jgv_in;
  int m_digits{DIGITS};
  int64_t m_seq{0};
  std::mutex m_sent_lock;
  std::vector<int64_t> m_sent_seq, m_sent_mono, m_sent_wall;
  Recording m_th_rec, m_jgv_rec;
};

namespace
{
int usage(const char* why)
{
  std::fprintf(stderr, "bench-peer-cxx: %s\nusage: bench-peer-cxx --out FILE [--jointnum N] "
               "[--width M] -f rtc.conf [OpenRTM options]\n", why);
  return 2;
}
}  // namespace

int main(int argc, char** argv)
{
  const char* out_path = nullptr;
  std::vector<char*> rtm_argv{argv[0]};
  for (int i = 1; i < argc; ++i)
    {
      std::string arg(argv[i]);
      bool ours = arg == "--out" || arg == "--jointnum" || arg == "--width";
      if (!ours)
        {
          rtm_argv.push_back(argv[i]);
          continue;
        }
      if (i + 1 >= argc)
        {
          return usage((arg + " needs a value").c_str());
        }
      const char* value = argv[++i];
      char* end = nullptr;
      if (arg == "--out")
        {
          out_path = value;
        }
      else if (arg == "--jointnum")
        {
          g_jointnum = static_cast<int>(std::strtol(value, &end, 10));
          if (*end != '\0' || g_jointnum < 1 || g_jointnum > 64)
            {
              return usage("--jointnum: a whole number 1..64");
            }
        }
      else
        {
          g_width = std::strtod(value, &end);
          if (*end != '\0' || !std::isfinite(g_width))
            {
              return usage("--width: a number");
            }
        }
    }
  if (out_path == nullptr)
    {
      return usage("--out is required");
    }
  return standalone::run<BenchPeer>(
      rtm_argv, peer_spec, [](BenchPeer& /*peer*/) {},
      [out_path](BenchPeer& peer) {
        if (peer.save(out_path))
          {
            return 0;
          }
        std::fprintf(stderr, "bench-peer-cxx: no recordings written to %s\n", out_path);
        return 1;
      });
}
