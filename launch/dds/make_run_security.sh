#!/bin/sh
# Makes DIR a run's DDS Security directory (agent/dds/security.hpp): a CA of the run's own, a key
# and certificate for every identity that has a permissions_<identity>.xml in DIR, and the
# governance and permissions documents signed by the CA (S/MIME, as DDS Security reads them).
# The documents themselves are written from the DDS contract by the tools (tacc_security,
# tacc_launch --security on, tacc_trainer --security on) before this runs. The CA's key is
# deleted at the end: nothing more can be signed for the run. Keys are EC P-256, readable by the
# owner only.
#   make_run_security.sh DIR [DAYS]
set -eu
dir=$1
days=${2:-7}
command -v openssl >/dev/null 2>&1 || { echo "make_run_security.sh: openssl not found (launch/bootstrap.sh installs it)" >&2; exit 1; }
[ -f "$dir/governance.xml" ] || { echo "make_run_security.sh: $dir/governance.xml not found" >&2; exit 1; }
umask 077
cd "$dir"

openssl ecparam -name prime256v1 -genkey -noout -out ca.key.pem
openssl req -new -x509 -sha256 -key ca.key.pem -out ca.cert.pem -days "$days" \
  -subj "/CN=tacc run CA" -addext "basicConstraints=critical,CA:TRUE" 2>/dev/null
serial=1
found=0
for permissions in permissions_*.xml; do
  [ -f "$permissions" ] || continue
  id=${permissions#permissions_}
  id=${id%.xml}
  openssl ecparam -name prime256v1 -genkey -noout -out "$id.key.pem"
  openssl req -new -sha256 -key "$id.key.pem" -out "$id.csr" -subj "/CN=tacc_$id" 2>/dev/null
  openssl x509 -req -sha256 -in "$id.csr" -CA ca.cert.pem -CAkey ca.key.pem -set_serial "$serial" \
    -days "$days" -out "$id.cert.pem" 2>/dev/null
  rm -f "$id.csr"
  openssl smime -sign -in "$permissions" -text -out "permissions_$id.p7s" \
    -signer ca.cert.pem -inkey ca.key.pem
  serial=$((serial + 1))
  found=$((found + 1))
done
[ "$found" -gt 0 ] || { echo "make_run_security.sh: no permissions_*.xml in $dir" >&2; exit 1; }
openssl smime -sign -in governance.xml -text -out governance.p7s -signer ca.cert.pem -inkey ca.key.pem
rm -f ca.key.pem
