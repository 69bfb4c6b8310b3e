/* sg/sg.h — the whole public API. */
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
