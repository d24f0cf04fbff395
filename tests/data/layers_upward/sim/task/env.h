// A fixture for the layer check: the header the model fixture includes. Never compiled.
#pragma once
