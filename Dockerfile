# The I3SA PI image: `run_i3sa`, a drop-in for the EUROBENCH reference PI (eurobench/eb_hum_bench), from PyPI
# wheels only (no RBDL, Boost or Lua builds). Build: `docker build -t i3sa-pi .`. It runs the reference's calls
# unchanged, the PI name first (the entry point drops it):
#   docker run --rm -v IN:/in -v OUT:/out i3sa-pi run_i3sa.py --conf /in/reemc_conf/robot.yaml ... --out /out
#   docker run --rm -v IN:/in -v OUT:/out i3sa-pi run_i3sa /in/robot.yaml /in/robot_model.lua /in/pos.csv ... /out
# See docs/eurobench-pi.md.
FROM python:3.11-slim

WORKDIR /src
COPY pyproject.toml README.md LICENSE ./
COPY analysis analysis
COPY conductor conductor
COPY configs configs
COPY db db
COPY i3sa_errors i3sa_errors
COPY i3sa_records i3sa_records
COPY robot_config robot_config
COPY sim sim
RUN pip install --no-cache-dir . && rm -rf /src

# as the reference image: an unprivileged user, home as the working directory
RUN useradd -ms /bin/bash pi_runner
USER pi_runner
WORKDIR /home/pi_runner
ENTRYPOINT ["run_i3sa"]
