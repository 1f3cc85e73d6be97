# Published values of goc-fdr-paper.tex used only as the report's comparison column and in
# tests. Table II prints 3D-SG transmission as "<1" ms.
source: goc-fdr-paper.tex, Table II and Sec. V-F (RGB-D uplink)
thresholds: {B1: 23.7 MHz, B2: 430.8 MHz}
cells:
  - {bandwidth: 1 MHz, scheme: local_task, stage: uplink, below_ms: 1}
  - {bandwidth: 1 MHz, scheme: local_task, stage: end_to_end, latency_ms: 122.8}
  - {bandwidth: 1 MHz, scheme: local_motion, stage: uplink, latency_ms: 247.18}
  - {bandwidth: 1 MHz, scheme: local_motion, stage: end_to_end, latency_ms: 637.3}
  - {bandwidth: 1 MHz, scheme: edge, stage: uplink, latency_ms: 5218.9}
  - {bandwidth: 1 MHz, scheme: edge, stage: end_to_end, latency_ms: 5314.7}
  - {bandwidth: 24 MHz, scheme: local_task, stage: uplink, below_ms: 1}
  - {bandwidth: 24 MHz, scheme: local_task, stage: end_to_end, latency_ms: 122.5}
  - {bandwidth: 24 MHz, scheme: local_motion, stage: uplink, latency_ms: 14.65}
  - {bandwidth: 24 MHz, scheme: local_motion, stage: end_to_end, latency_ms: 404.81}
  - {bandwidth: 24 MHz, scheme: edge, stage: uplink, latency_ms: 308.98}
  - {bandwidth: 24 MHz, scheme: edge, stage: end_to_end, latency_ms: 404.8}
  - {bandwidth: 431 MHz, scheme: local_task, stage: uplink, below_ms: 1}
  - {bandwidth: 431 MHz, scheme: local_task, stage: end_to_end, latency_ms: 122.5}
  - {bandwidth: 431 MHz, scheme: local_motion, stage: uplink, latency_ms: 1.28}
  - {bandwidth: 431 MHz, scheme: local_motion, stage: end_to_end, latency_ms: 391.44}
  - {bandwidth: 431 MHz, scheme: edge, stage: uplink, latency_ms: 26.92}
  - {bandwidth: 431 MHz, scheme: edge, stage: end_to_end, latency_ms: 122.74}
