// bench/floor.py's two processes in C++ (omniORB, the OpenRTM::InPortCdr stubs of the
// OpenRTM-aist installation): what the C++ peer's side of a put costs, so that the
// floor case can measure the Python side against a C++ counterpart, the call pattern
// of the C++ peer (two puts back to back per cycle from one thread).
//
//     bench-floor-cxx serve --ior-file FILE [--unix]
//     bench-floor-cxx call --ior-file FILE --rate 1000 --duration 10 --calls 2 [--steady]
//
// Same arguments and output as bench/floor.py: "call" runs the loop alone for half of
// duration, then with the puts, and prints "CPU_ALONE CPU_WITH_CALLS PUTS" (seconds);
// --steady: the puts for the whole duration (a peer of `bench.floor both`).
// Every endpoint is on 127.0.0.1 (and, with --unix, omniORB's Unix-domain transport).
// OpenRTM::InPortCdr: DataPort_OpenRTM.idl in 2.x, DataPort.idl in 1.x
#if __has_include(<rtm/idl/DataPort_OpenRTMSkel.h>)
#include <rtm/idl/DataPort_OpenRTMSkel.h>
#else
#include <rtm/idl/DataPortSkel.h>
#endif

#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <fstream>
#include <string>
#include <vector>

#include <sys/resource.h>

namespace
{
const size_t PAYLOAD = 80;  // bench/floor.py's payload: a TimedDoubleSeq of 7 doubles, padded

class Sink : public virtual POA_OpenRTM::InPortCdr
{
public:
  OpenRTM::PortStatus put(const OpenRTM::CdrData& /*data*/) override
  {
    return OpenRTM::PORT_OK;
  }
};

double cpu_s()
{
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  return usage.ru_utime.tv_sec + usage.ru_stime.tv_sec +
         (usage.ru_utime.tv_usec + usage.ru_stime.tv_usec) / 1e6;
}

int64_t monotonic_ns()
{
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<int64_t>(ts.tv_sec) * 1000000000 + ts.tv_nsec;
}

// count cycles on absolute deadlines making `calls` puts each; CPU seconds used
double loop(OpenRTM::InPortCdr_ptr sink, const OpenRTM::CdrData& data, double rate,
            long count, int calls)
{
  const int64_t period = static_cast<int64_t>(1e9 / rate + 0.5);
  double cpu0 = cpu_s();
  int64_t deadline = monotonic_ns();
  for (long i = 0; i < count; ++i)
    {
      for (int c = 0; c < calls; ++c)
        {
          sink->put(data);
        }
      deadline += period;
      timespec ts{static_cast<time_t>(deadline / 1000000000),
                  static_cast<long>(deadline % 1000000000)};
      clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr);
    }
  return cpu_s() - cpu0;
}

int usage()
{
  std::fprintf(stderr, "usage: bench-floor-cxx serve --ior-file FILE [--unix]\n"
                       "       bench-floor-cxx call --ior-file FILE [--rate HZ] "
                       "[--duration S] [--calls N]\n");
  return 2;
}
}  // namespace

int main(int argc, char** argv)
{
  if (argc < 2)
    {
      return usage();
    }
  std::string command(argv[1]), ior_file;
  bool unix_endpoint = false, steady = false;
  double rate = 1000.0, duration = 10.0;
  int calls = 2;
  for (int i = 2; i < argc; ++i)
    {
      std::string arg(argv[i]);
      if (arg == "--unix" || arg == "--steady")
        {
          (arg == "--unix" ? unix_endpoint : steady) = true;
          continue;
        }
      if (i + 1 >= argc)
        {
          return usage();
        }
      const char* value = argv[++i];
      if (arg == "--ior-file")
        {
          ior_file = value;
        }
      else if (arg == "--rate")
        {
          rate = std::atof(value);
        }
      else if (arg == "--duration")
        {
          duration = std::atof(value);
        }
      else if (arg == "--calls")
        {
          calls = std::atoi(value);
        }
      else
        {
          return usage();
        }
    }
  if (ior_file.empty() || (command != "serve" && command != "call") || rate <= 0 ||
      duration <= 0 || calls < 0)
    {
      return usage();
    }
  std::vector<char*> orb_argv{argv[0], const_cast<char*>("-ORBendPoint"),
                              const_cast<char*>("giop:tcp:127.0.0.1:")};
  if (command == "serve" && unix_endpoint)
    {
      orb_argv.push_back(const_cast<char*>("-ORBendPoint"));
      orb_argv.push_back(const_cast<char*>("giop:unix:"));
    }
  int orb_argc = static_cast<int>(orb_argv.size());
  orb_argv.push_back(nullptr);
  CORBA::ORB_var orb = CORBA::ORB_init(orb_argc, orb_argv.data());
  if (command == "serve")
    {
      CORBA::Object_var obj = orb->resolve_initial_references("RootPOA");
      PortableServer::POA_var poa = PortableServer::POA::_narrow(obj);
      poa->the_POAManager()->activate();
      Sink* sink = new Sink();
      PortableServer::ObjectId_var id = poa->activate_object(sink);
      CORBA::Object_var ref = poa->id_to_reference(id);
      CORBA::String_var ior = orb->object_to_string(ref);
      std::string tmp = ior_file + ".tmp";
      {
        std::ofstream out(tmp);
        out << ior.in();
      }
      std::rename(tmp.c_str(), ior_file.c_str());
      orb->run();
      return 0;
    }
  std::ifstream in(ior_file);
  std::string ior((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  CORBA::Object_var obj = orb->string_to_object(ior.c_str());
  OpenRTM::InPortCdr_var sink = OpenRTM::InPortCdr::_narrow(obj);
  OpenRTM::CdrData data;
  data.length(PAYLOAD);
  std::memset(data.get_buffer(), 0, PAYLOAD);
  sink->put(data);  // connect before measuring
  long count = static_cast<long>(duration * rate / (steady ? 1 : 2) + 0.5);
  if (count < 1)
    {
      count = 1;
    }
  double alone = steady ? 0.0 : loop(sink, data, rate, count, 0);
  double with_calls = loop(sink, data, rate, count, calls);
  std::printf("%f %f %ld\n", alone, with_calls, count * calls);
  std::fflush(stdout);
  orb->destroy();
  return 0;
}
