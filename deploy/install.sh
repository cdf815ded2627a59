#!/usr/bin/env bash
# Install the sinsd daemons, sinsctl, their configs and systemd units (deploy/README.md).
#
#   deploy/install.sh [--no-build] [--dry-run] [--uninstall] [DESTDIR=DIR]
#
#   --no-build   use the binaries already in target/release (e.g. built as yourself
#                before running this script with sudo, whose PATH may lack cargo)
#   --dry-run    print what would be done, change nothing
#   --uninstall  remove what an install put in place; keeps /etc/sinsd,
#                /var/lib/sinsd and the sinsd user (printed how to remove them)
#   DESTDIR=DIR  (argument or environment) stage into DIR instead of /: no user is
#                created, systemd-tmpfiles and systemctl are not run
#
# The paths are fixed because the units name them: binaries in /usr/local/bin,
# configs in /etc/sinsd, units in /etc/systemd/system, tmpfiles.d and sysusers.d
# entries in /etc. Existing configs are never overwritten: a changed shipped
# config is installed next to it as FILE.dist.
set -euo pipefail

repo=$(cd "$(dirname "$0")/.." && pwd)
deploy=$repo/deploy
daemons=(imu gnss log integrator estimator supervisor)
# Installed but not part of sinsd.target: enabled by hand where a consumer wants
# NMEA (deploy/optional/, docs/nmea.md) or the status page (docs/daemons.md "sinsd-web").
optional=(nmea-out web)

build=1
dry_run=0
uninstall=0
destdir=${DESTDIR:-}
for arg in "$@"; do
    case $arg in
    --no-build) build=0 ;;
    --dry-run) dry_run=1 ;;
    --uninstall) uninstall=1 ;;
    DESTDIR=*) destdir=${arg#DESTDIR=} ;;
    -h | --help)
        sed -n '2,/^set -euo/{/^set -euo/d;s/^# \{0,1\}//;p}' "$0"
        exit 0
        ;;
    *)
        echo "install.sh: unknown argument '$arg' (see --help)" >&2
        exit 2
        ;;
    esac
done
if [[ -n $destdir ]]; then
    destdir=$(realpath -m "$destdir")
    [[ $destdir != / ]] || destdir=
fi

bin_dir=$destdir/usr/local/bin
doc_dir=$destdir/usr/local/share/doc/sinsd
etc_dir=$destdir/etc/sinsd
unit_dir=$destdir/etc/systemd/system
tmpfiles_conf=$destdir/etc/tmpfiles.d/sinsd.conf
sysusers_conf=$destdir/etc/sysusers.d/sinsd.conf
release_dir=${CARGO_TARGET_DIR:-$repo/target}/release

# Run a command, or print it with --dry-run.
run() {
    if ((dry_run)); then
        printf '+'
        printf ' %q' "$@"
        printf '\n'
    else
        "$@"
    fi
}

# The live system (not a staging install) with systemd as the init system.
systemd_running() {
    [[ -z $destdir && -d /run/systemd/system ]] && command -v systemctl >/dev/null 2>&1
}

if [[ -z $destdir ]] && ((!dry_run)) && [[ $(id -u) -ne 0 ]]; then
    echo "install.sh: installing into / needs root. Build as yourself, then install:" >&2
    echo "  cargo build --release -p sinsd -p sinsctl && sudo deploy/install.sh --no-build" >&2
    echo "or stage it: deploy/install.sh DESTDIR=/tmp/sinsd-stage" >&2
    exit 1
fi

units=()
for d in "${daemons[@]}"; do
    units+=("sinsd-$d.service")
done
units+=(sinsd.target)
optional_units=()
for d in "${optional[@]}"; do
    optional_units+=("sinsd-$d.service")
done

if ((uninstall)); then
    if systemd_running; then
        run systemctl disable --now sinsd.target || true
        run systemctl disable --now "${optional_units[@]}" || true
        run systemctl stop "${units[@]}" || true
    fi
    for u in "${units[@]}" "${optional_units[@]}"; do
        run rm -f "$unit_dir/$u"
    done
    for d in "${daemons[@]}" "${optional[@]}"; do
        run rm -f "$bin_dir/sinsd-$d"
    done
    run rm -f "$bin_dir/sinsctl" "$tmpfiles_conf" "$sysusers_conf"
    run rm -rf "$doc_dir"
    if systemd_running; then
        run systemctl daemon-reload
        run systemctl reset-failed "${units[@]}" "${optional_units[@]}" || true
    fi
    if ((dry_run)); then
        echo "Dry run: nothing was changed."
        exit 0
    fi
    echo "Removed the binaries, units, tmpfiles.d and sysusers.d entries."
    echo "Kept (remove by hand if wanted): $etc_dir (configs), $destdir/var/lib/sinsd (state),"
    echo "$destdir/run/sinsd (gone at reboot) and the user: userdel sinsd"
    exit 0
fi

if ((build)); then
    if ((dry_run)) || command -v cargo >/dev/null 2>&1; then
        (cd "$repo" && run cargo build --release -p sinsd -p sinsd-web -p sinsctl)
    else
        echo "install.sh: cargo not found (under sudo?): build first, then use --no-build" >&2
        exit 1
    fi
fi
if ((!dry_run)); then
    for b in "${daemons[@]/#/sinsd-}" "${optional[@]/#/sinsd-}" sinsctl; do
        if [[ ! -x $release_dir/$b ]]; then
            echo "install.sh: $release_dir/$b is missing: cargo build --release -p sinsd -p sinsd-web -p sinsctl" >&2
            exit 1
        fi
    done
fi

# The user first, so that /run/sinsd can be given to it.
run install -D -m 0644 "$deploy/sysusers.d/sinsd.conf" "$sysusers_conf"
if [[ -z $destdir ]]; then
    if command -v systemd-sysusers >/dev/null 2>&1; then
        run systemd-sysusers "$sysusers_conf"
    else
        echo "skipped: systemd-sysusers not found; create the system user and group sinsd yourself"
    fi
fi
run install -D -m 0644 "$deploy/tmpfiles.d/sinsd.conf" "$tmpfiles_conf"
if [[ -z $destdir ]]; then
    if command -v systemd-tmpfiles >/dev/null 2>&1; then
        run systemd-tmpfiles --create "$tmpfiles_conf"
    else
        echo "skipped: systemd-tmpfiles not found; create /run/sinsd (0750 sinsd:sinsd) yourself"
    fi
fi

run install -d -m 0755 "$bin_dir"
for b in "${daemons[@]/#/sinsd-}" "${optional[@]/#/sinsd-}" sinsctl; do
    run install -m 0755 "$release_dir/$b" "$bin_dir/$b"
done

# Configs hold no secrets: world-readable, writable by root only (the daemons
# cannot write them anyway: ProtectSystem=strict).
run install -d -m 0755 "$etc_dir"
configs=("$deploy/iceoryx2.toml")
for c in "$deploy"/config/*.toml; do
    configs+=("$c")
done
for c in "${configs[@]}"; do
    target=$etc_dir/$(basename "$c")
    if [[ ! -e $target ]]; then
        run install -m 0644 "$c" "$target"
    elif ! cmp -s "$c" "$target"; then
        echo "keeping $target (differs from the shipped one, installed as $target.dist)"
        run install -m 0644 "$c" "$target.dist"
    fi
done

run install -d -m 0755 "$unit_dir"
for u in "${units[@]}"; do
    run install -m 0644 "$deploy/systemd/$u" "$unit_dir/$u"
done
for u in "${optional_units[@]}"; do
    run install -m 0644 "$deploy/optional/$u" "$unit_dir/$u"
done
run install -D -m 0644 "$deploy/README.md" "$doc_dir/README.md"

if systemd_running; then
    run systemctl daemon-reload
fi
if ((dry_run)); then
    echo "Dry run: nothing was changed."
elif [[ -n $destdir ]]; then
    echo "Staged into $destdir (no user created, systemd not touched)."
elif systemd_running; then
    echo "Installed. Start: systemctl start sinsd.target; at boot: systemctl enable sinsd.target"
    echo "NMEA output for radar/ECDIS/autopilot (optional): edit $etc_dir/nmea-out.toml, then"
    echo "  systemctl enable --now sinsd-nmea-out"
    echo "(a running system picks up new binaries with: systemctl restart sinsd.target)"
else
    echo "Installed; systemd is not running here, so nothing was reloaded or started."
fi
