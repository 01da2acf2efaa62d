# cfsim with one service per container (README "Docker"):
#   docker compose -p cfsim -f docker/compose.yaml up --build --exit-code-from timemaster
# (Debian 12's docker-compose 1.29 reads this file too: `docker-compose -p cfsim ...`.)
# The one-shot "setup" resolves the scenario (CFSIM_SCENARIO, default paper/lemniscate) into
# the shared volume, with one LAN Cyclone configuration per service (docker/hosts: unicast
# peers by service name, no multicast); then every service runs from it. The time-master's
# exit status is the run's; run.cbor and summary.json stay in the volume:
#   docker compose -p cfsim -f docker/compose.yaml cp recorder:/out/run.cbor .
# This lineup is the white-box object's (physics, controller, sensors, estimator, trajectory,
# recorder): a scenario with other participants needs matching services and docker/hosts lines.
# No top-level `name:` (docker-compose 1.29 refuses it): the project name is -p cfsim.

x-cfsim: &cfsim
  image: cfsim:local
  build:
    context: ..
    dockerfile: docker/Dockerfile
  volumes:
    - run:/out
  working_dir: /out

services:
  setup:
    <<: *cfsim
    command: [cfsim-launch, "${CFSIM_SCENARIO:-paper/lemniscate}", --out, /out,
              --hosts, /opt/cfsim/docker/hosts, --print]

  # Each service resolves the names of those started before it (depends_on, a chain): then
  # every pair has one side that knows the other's address, and unicast discovery meets.
  recorder:
    <<: *cfsim
    environment:
      CYCLONEDDS_URI: file:///out/cyclonedds-recorder.xml
    command: [cfsim-recorder, --scenario, /out/scenario.yaml, --name, recorder,
              --log, /out/run.cbor]
    depends_on:
      setup: {condition: service_completed_successfully}

  physics:
    <<: *cfsim
    environment:
      CYCLONEDDS_URI: file:///out/cyclonedds-physics.xml
    command: [cfsim-physics, --scenario, /out/scenario.yaml, --name, physics]
    depends_on:
      setup: {condition: service_completed_successfully}
      recorder: {condition: service_started}

  controller:
    <<: *cfsim
    environment:
      CYCLONEDDS_URI: file:///out/cyclonedds-controller.xml
    command: [cfsim-controller, --scenario, /out/scenario.yaml, --name, controller]
    depends_on:
      setup: {condition: service_completed_successfully}
      physics: {condition: service_started}

  sensors:
    <<: *cfsim
    environment:
      CYCLONEDDS_URI: file:///out/cyclonedds-sensors.xml
    command: [cfsim-sensors, --scenario, /out/scenario.yaml, --name, sensors]
    depends_on:
      setup: {condition: service_completed_successfully}
      controller: {condition: service_started}

  estimator:
    <<: *cfsim
    environment:
      CYCLONEDDS_URI: file:///out/cyclonedds-estimator.xml
    command: [cfsim-estimator, --scenario, /out/scenario.yaml, --name, estimator]
    depends_on:
      setup: {condition: service_completed_successfully}
      sensors: {condition: service_started}

  trajectory:
    <<: *cfsim
    environment:
      CYCLONEDDS_URI: file:///out/cyclonedds-trajectory.xml
    command: [cfsim-trajectory, --scenario, /out/scenario.yaml, --name, trajectory]
    depends_on:
      setup: {condition: service_completed_successfully}
      estimator: {condition: service_started}

  timemaster:
    <<: *cfsim
    environment:
      CYCLONEDDS_URI: file:///out/cyclonedds-timemaster.xml
    command: [cfsim-timemaster, --scenario, /out/scenario.yaml, --summary, /out/summary.json]
    depends_on:
      setup: {condition: service_completed_successfully}
      trajectory: {condition: service_started}

volumes:
  run:
