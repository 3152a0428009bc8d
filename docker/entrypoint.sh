#!/bin/sh
# Entry point of the mimic image: runs the given mimic executable with the deployment's DDS
# settings taken from the environment (set by deploy/docker-compose.yml from the site's env file):
#   MIMIC_DDS_CONFIG        a dds profile file, e.g. /etc/mimic/dds/fast-unicast.yaml
#   MIMIC_DOMAIN            dds.domain_id
#   MIMIC_HOST_IP           this machine's address on the operator<->robot link (dds.interfaces)
#   MIMIC_PEERS             comma-separated unicast peers, usually both machines (dds.peers)
#   MIMIC_DISCOVERY_SERVER  ip:port of a Fast DDS discovery server (dds.discovery_server)
#   MIMIC_SECURITY          on: DDS-Security with the deployment mounted at /etc/mimic/security
#                           (dds.security.*; each process uses the identity named after it)
# Unset or empty variables leave the executable's own setting alone. The node's later --set
# arguments still win: they come after these.
set -eu
[ $# -gt 0 ] || set -- mimic --help
prog="$1"; shift
if [ "${MIMIC_DDS_ARGS:-1}" = "0" ]; then exec "$prog" "$@"; fi

pre=""
[ -n "${MIMIC_DDS_CONFIG:-}" ] && pre="$pre --config $MIMIC_DDS_CONFIG"
[ -n "${MIMIC_DOMAIN:-}" ] && pre="$pre --set dds.domain_id=$MIMIC_DOMAIN"
[ -n "${MIMIC_HOST_IP:-}" ] && pre="$pre --set dds.interfaces=[$MIMIC_HOST_IP]"
[ -n "${MIMIC_PEERS:-}" ] && pre="$pre --set dds.peers=[$MIMIC_PEERS]"
[ -n "${MIMIC_DISCOVERY_SERVER:-}" ] && pre="$pre --set dds.discovery_server=$MIMIC_DISCOVERY_SERVER"
if [ "${MIMIC_SECURITY:-off}" = "on" ]; then
  pre="$pre --set dds.security.enabled=true --set dds.security.directory=/etc/mimic/security"
fi
# `mimic <command>` takes its options after the command name; the others take them anywhere
if [ "$prog" = "mimic" ] && [ $# -gt 0 ]; then
  cmd="$1"; shift
  # shellcheck disable=SC2086  # $pre is a list of words without spaces inside them
  exec mimic "$cmd" $pre "$@"
fi
# shellcheck disable=SC2086
exec "$prog" $pre "$@"
