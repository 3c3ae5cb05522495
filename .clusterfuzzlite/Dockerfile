# ClusterFuzzLite / OSS-Fuzz build image for quatcheck's fuzz targets.
# Build context: the repository root (ClusterFuzzLite's default).
FROM gcr.io/oss-fuzz-base/base-builder
# The Debian/Ubuntu packages the configure step needs (scripts/install-deps.sh
# lists the full set; only what the fuzzers' CMake configure and build use here).
RUN apt-get update && apt-get install -y --no-install-recommends \
      ninja-build python3 python3-pip git \
      libboost-dev libmpfr-dev libgmp-dev libglm-dev \
      libgtest-dev nlohmann-json3-dev libfmt-dev && \
    rm -rf /var/lib/apt/lists/*
# The base image's Ubuntu is older than Debian 12: CMake >= 3.25, Eigen 3.4,
# RapidCheck and CLI11 (all required by the top-level CMakeLists.txt) come from
# pip / their upstream releases instead.
RUN pip3 install --no-cache-dir 'cmake>=3.25,<4'
RUN git clone --depth 1 --branch 3.4.0 https://gitlab.com/libeigen/eigen.git /tmp/eigen && \
    cmake -S /tmp/eigen -B /tmp/eigen/build -DBUILD_TESTING=OFF -DEIGEN_BUILD_DOC=OFF && \
    cmake --install /tmp/eigen/build && rm -rf /tmp/eigen
RUN git clone --depth 1 https://github.com/emil-e/rapidcheck.git /tmp/rapidcheck && \
    cmake -S /tmp/rapidcheck -B /tmp/rapidcheck/build -DRC_INSTALL_ALL_EXTRAS=ON && \
    cmake --build /tmp/rapidcheck/build -j"$(nproc)" && cmake --install /tmp/rapidcheck/build && \
    rm -rf /tmp/rapidcheck
RUN git clone --depth 1 --branch v2.3.2 https://github.com/CLIUtils/CLI11.git /tmp/cli11 && \
    cmake -S /tmp/cli11 -B /tmp/cli11/build -DCLI11_BUILD_TESTS=OFF -DCLI11_BUILD_EXAMPLES=OFF && \
    cmake --install /tmp/cli11/build && rm -rf /tmp/cli11
COPY . $SRC/quatcheck
WORKDIR $SRC/quatcheck
COPY .clusterfuzzlite/build.sh $SRC/
