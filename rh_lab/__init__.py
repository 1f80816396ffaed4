"""The lab harness the demo, the bench and the tests share: real processes
(:mod:`rh_lab.processes`: omniNames on a free loopback port, process groups, rtshell),
rtc.conf files (:mod:`rh_lab.rtcconf`), hosts in network namespaces
(:mod:`rh_lab.netns`) and the demo system (:mod:`rh_lab.system`)."""
