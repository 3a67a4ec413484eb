// Hierarchical radiosity (part of hrad::core): the patch forest, links, oracles, estimators and
// the solver.
#pragma once

#include "hrad/hierarchical/estimator.hpp"
#include "hrad/hierarchical/link.hpp"
#include "hrad/hierarchical/oracle.hpp"
#include "hrad/hierarchical/solver.hpp"
#include "hrad/hierarchical/statistics.hpp"
