# Shared shell helpers of tools/check and tools/demo (sourced, not run).

# Python (tools/eval, tools/demo's report, CMake's FindPython3) without the
# user's site-packages: the README's commands read nothing outside the clone
# but the system (docs/install.md, "What the README's commands touch").
export PYTHONNOUSERSITE=1

betamu_root() { cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd; }

# betamu_install_packages FILE: installs, with non-interactive apt-get, the
# packages of FILE that are not installed yet. Nothing happens when all are.
betamu_install_packages() {
  local file=$1 missing=() pkg
  while read -r pkg; do
    pkg=${pkg%%#*}; pkg=${pkg//[[:space:]]/}
    [ -n "$pkg" ] || continue
    if ! dpkg-query -W -f='${Status}' "$pkg" 2>/dev/null | grep -q 'install ok installed'; then
      missing+=("$pkg")
    fi
  done < "$file"
  if [ ${#missing[@]} -eq 0 ]; then
    return 0
  fi
  echo "installing Debian packages: ${missing[*]}"
  local sudo=
  [ "$(id -u)" -eq 0 ] || sudo=sudo
  export DEBIAN_FRONTEND=noninteractive
  $sudo apt-get update -qq || return 1
  $sudo apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null || return 1
}
