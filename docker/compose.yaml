# flockmap's swarm in containers: a monitor, a leader and 7 agents (the paper scenario), one
# process per container, each with an address of its own on a compose network, talking over
# UDP as they would across machines. docker/README.md says how to run it; in short (from the
# repository's root, after scripts/images.sh):
#
#   docker compose -f docker/compose.yaml up          # --profile peers: every address listed
#   FLOCKMAP_DDS="--profile server --server 10.231.40.2:11811" \
#     docker compose -f docker/compose.yaml --profile server up   # with a discovery server
#
# Variables (all optional):
#   FLOCKMAP_IMAGE      the image (localhost/flockmap:latest, built by scripts/images.sh)
#   FLOCKMAP_SCENARIOS  the folder mounted at /scenarios (../scenarios, relative to this file)
#   FLOCKMAP_SCENARIO   the scenario file in it (paper.yaml)
#   FLOCKMAP_OUT        where the monitor writes the run (../results/compose)
#   FLOCKMAP_DDS        the DDS options of every process (--profile peers --peers EVERY ADDRESS)
#   FLOCKMAP_ARGS       more options for every process, e.g. "--agents 3 --domain 5"
# Fewer agents: name the services to start and say how many, e.g.
#   FLOCKMAP_ARGS="--agents 3" docker compose -f docker/compose.yaml up monitor leader agent-0 agent-1 agent-2
# More agents: copy an agent's block (its id and address) and add the address to FLOCKMAP_DDS.
#
# Shared memory: none. The peers and server profiles use UDP only (no Fast DDS shared-memory
# transport), and every container keeps its own /dev/shm (ipc: private), so nothing bypasses the
# network between containers, as between machines (docker/README.md: what was measured).

x-flockmap: &flockmap
  image: ${FLOCKMAP_IMAGE:-localhost/flockmap:latest}
  ipc: private
  environment:
    FLOCKMAP_SCENARIO: /scenarios/${FLOCKMAP_SCENARIO:-paper.yaml}
    FLOCKMAP_DDS: ${FLOCKMAP_DDS:---profile peers --peers 10.231.40.10,10.231.40.11,10.231.40.20,10.231.40.21,10.231.40.22,10.231.40.23,10.231.40.24,10.231.40.25,10.231.40.26}
    FLOCKMAP_ARGS: ${FLOCKMAP_ARGS:-}
  # Each service's command, then the options every process shares.
  entrypoint: ["sh", "-c", 'exec "$$@" --scenario "$$FLOCKMAP_SCENARIO" $$FLOCKMAP_DDS $$FLOCKMAP_ARGS', "flockmap"]
  volumes:
    - ${FLOCKMAP_SCENARIOS:-../scenarios}:/scenarios:ro

services:
  # Only with `--profile server`: a Fast DDS discovery server (`fastdds discovery -i 0`).
  discovery:
    image: ${FLOCKMAP_IMAGE:-localhost/flockmap:latest}
    profiles: [server]
    ipc: private
    command: fast-discovery-server -i 0 -l 10.231.40.2 -p 11811
    networks: {flockmap: {ipv4_address: 10.231.40.2}}
  monitor:
    <<: *flockmap
    command: flockmap-monitor --out /out
    volumes:
      - ${FLOCKMAP_SCENARIOS:-../scenarios}:/scenarios:ro
      - ${FLOCKMAP_OUT:-../results/compose}:/out
    networks: {flockmap: {ipv4_address: 10.231.40.10}}
  leader:
    <<: *flockmap
    command: flockmap-leader
    networks: {flockmap: {ipv4_address: 10.231.40.11}}
  agent-0:
    <<: *flockmap
    command: flockmap-agent --id 0
    networks: {flockmap: {ipv4_address: 10.231.40.20}}
  agent-1:
    <<: *flockmap
    command: flockmap-agent --id 1
    networks: {flockmap: {ipv4_address: 10.231.40.21}}
  agent-2:
    <<: *flockmap
    command: flockmap-agent --id 2
    networks: {flockmap: {ipv4_address: 10.231.40.22}}
  agent-3:
    <<: *flockmap
    command: flockmap-agent --id 3
    networks: {flockmap: {ipv4_address: 10.231.40.23}}
  agent-4:
    <<: *flockmap
    command: flockmap-agent --id 4
    networks: {flockmap: {ipv4_address: 10.231.40.24}}
  agent-5:
    <<: *flockmap
    command: flockmap-agent --id 5
    networks: {flockmap: {ipv4_address: 10.231.40.25}}
  agent-6:
    <<: *flockmap
    command: flockmap-agent --id 6
    networks: {flockmap: {ipv4_address: 10.231.40.26}}

networks:
  flockmap:
    ipam:
      config:
        - subnet: 10.231.40.0/24
