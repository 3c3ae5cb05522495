#!/bin/bash -eu
# ClusterFuzzLite / OSS-Fuzz entry point: the Dockerfile copies this file to
# $SRC/build.sh; the work is done by fuzz/build.sh in the source tree.
exec bash -eu "$SRC/quatcheck/fuzz/build.sh"
