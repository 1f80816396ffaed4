// One OpenRTM-aist (1.2 or 2.x) component in a process of its own, run until SIGTERM or
// SIGINT: what the bench's C++ programs share (bench_peer.cpp, tool_client.cpp).
#ifndef RH_BENCH_STANDALONE_COMPONENT_H
#define RH_BENCH_STANDALONE_COMPONENT_H

#include <rtm/Manager.h>

#include <csignal>
#include <cstdio>
#include <vector>

namespace standalone
{
// What tells one program's component from another's in its profile.
struct Spec
{
  const char* id;  // implementation_id and type_name
  const char* description;
  const char* category;
};

// The factory of the one instance of Component (OpenRTM's factory and module-init hooks
// are plain function pointers, hence the statics).
template <class Component>
struct Factory
{
  static Spec spec;
  static Component* instance;

  static RTC::RtcBase* create(RTC::Manager* manager)
  {
    instance = new Component(manager);
    return instance;
  }

  static void destroy(RTC::RtcBase* rtc)
  {
    delete rtc;
  }

  static void init(RTC::Manager* manager)
  {
    const char* profile_list[] = {
        "implementation_id", spec.id, "type_name", spec.id, "description", spec.description,
        "category", spec.category, "version", "1.0.0", "vendor", "RH_HandCtrlWrapper project",
        "activity_type", "PERIODIC", "kind", "DataFlowComponent", "max_instance", "1",
        "language", "C++", "lang_type", "compile", ""};
    coil::Properties profile(profile_list);
    manager->registerFactory(profile, create, destroy);
    if (manager->createComponent(spec.id) == nullptr)
      {
        std::fprintf(stderr, "%s: could not create the component\n", spec.id);
      }
  }
};

template <class Component>
Spec Factory<Component>::spec{};
template <class Component>
Component* Factory<Component>::instance = nullptr;

// Starts OpenRTM's manager with ``rtm_argv`` (OpenRTM's options) and one Component of
// ``spec``; calls on_start(component), waits for SIGTERM or SIGINT, then returns
// on_stop(component) as the exit status (1 if the component could not be made) after
// the manager has shut down.
template <class Component, class Start, class Stop>
int run(std::vector<char*> rtm_argv, Spec spec, Start on_start, Stop on_stop)
{
  // Every thread OpenRTM and omniORB start inherits this mask: the signals reach sigwait.
  sigset_t stop_signals;
  sigemptyset(&stop_signals);
  sigaddset(&stop_signals, SIGTERM);
  sigaddset(&stop_signals, SIGINT);
  pthread_sigmask(SIG_BLOCK, &stop_signals, nullptr);

  Factory<Component>::spec = spec;
  rtm_argv.push_back(nullptr);
  RTC::Manager* manager = RTC::Manager::init(static_cast<int>(rtm_argv.size() - 1),
                                             rtm_argv.data());
  manager->setModuleInitProc(Factory<Component>::init);
  manager->activateManager();
  manager->runManager(true);
  int status = 1;
  Component* component = Factory<Component>::instance;
  if (component != nullptr)
    {
      on_start(*component);
      int signum = 0;
      sigwait(&stop_signals, &signum);
      status = on_stop(*component);
    }
#if RTM_MAJOR_VERSION >= 2
  manager->terminate();
  manager->join();
#else
  manager->shutdown();  // 1.2's terminate() and join() never returned here
#endif
  return status;
}
}  // namespace standalone

#endif
