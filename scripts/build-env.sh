# Sourced by the build scripts: new build folders use Ninja where it is
# installed (scripts/install-deps.sh installs it); a folder configured
# before keeps the generator it has, and CMAKE_GENERATOR set by the user wins.
if [ -z "${CMAKE_GENERATOR:-}" ] && command -v ninja > /dev/null; then
  export CMAKE_GENERATOR=Ninja
fi
