/**
 * @file
 * sg/sg.h — the whole public API but the MPI module: includes every other
 * header (sg/cluster.h separately, with the library sg_cluster).
 */
#ifndef SG_SG_H
#define SG_SG_H
#include "sg/status.h"
#include "sg/scene.h"
#include "sg/node.h"
#include "sg/params.h"
#include "sg/prim.h"
#include "sg/texture.h"
#include "sg/txn.h"
#include "sg/image.h"
#include "sg/pipe.h"
#include "sg/model.h"
#include "sg/lock.h"
#include "sg/wall.h"
#endif
